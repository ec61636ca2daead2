"""The seed 003 b747: model (truth physics), seed (the parameter set, citing the seed), and sensors
where it has its own."""
