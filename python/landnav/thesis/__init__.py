"""The 2004 study: its mechanization (``mechanization``), its experiments and the full-mode
comparison (``experiments``), its printed tables (``tables``), full mode on its reduced sensor
set (``reduced``) and simulated Gyroview logs of its experiments (``logs``)."""
