"""The seed 001 dora: model (truth physics), seed (the parameter set, citing the seed), and sensors
where it has its own."""
