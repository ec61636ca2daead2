"""What every plant shares: integrators, the environment (atmosphere, wind), the shared sensor
models and the battery."""
