"""Sensor characterisation: Allan deviation and noise fits in filter units (``noise``), and
calibration from six static positions or rotations of known angle (``calibrate``)."""

from landnav.characterize.noise import *  # noqa: F401,F403
from landnav.characterize.calibrate import *  # noqa: F401,F403,E402
