// Placeholder until the decomposition pipeline lands.
