"""Parameter sets, each citing the seed document and section it comes from."""
