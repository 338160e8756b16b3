"""Figures (matplotlib, Agg): ``analysis`` (Allan deviation, outage growth, studies, errors
with their stds), ``run`` (a results folder: track, error grid, IMU errors, innovations),
``thesis`` (the 2004 study's experiments). Figures draw what they are given; none navigates."""
