"""GNSS from raw measurements: satellite positions and clocks from broadcast ephemerides
(orbits), the signal's atmospheric delays (atmosphere) and the receiver-satellite geometry
(geometry). The engine layer, beside processing; it reads no file."""
