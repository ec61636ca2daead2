"""One package per vehicle, the same file names in each: stack (the FlightStack), modes, params,
guidance, laws (pure control laws), estimation/design where the vehicle has its own, and study
(the seed study; an edge module: it imports the plant)."""
