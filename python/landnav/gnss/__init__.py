"""GNSS from raw measurements: satellite positions and clocks from broadcast ephemerides
(orbits). The engine layer, beside processing; it reads no file."""
