"""GNSS from raw measurements: satellite positions and clocks from broadcast ephemerides
(orbits), the signal's atmospheric delays (atmosphere), the receiver-satellite geometry
(geometry) and single-point positioning (spp). The engine layer, beside processing; it reads
no file."""
