"""Flight-stack pieces of the seed 001 DORA airship: design from a linearisation, the three
observer configurations of the seed, the LQR law and an ArduPilot-style PID cascade. Nothing
here imports the plant: the composition root hands in the model function."""
