"""The seed 002 quadcopter flight stack (ArduCopter modes): stack, modes, params, study."""
