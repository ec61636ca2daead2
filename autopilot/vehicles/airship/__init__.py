"""The seed 000 airship flight stack: control laws, estimator adapter, guidance, parameters."""
