"""aodi: additive-output-decomposition dynamic-inversion tracking control."""
