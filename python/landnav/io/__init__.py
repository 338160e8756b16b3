"""Readers and writers. Readers check and convert to SI at the edge; they never filter."""

from landnav.io.kfgins import (
    read_gnss, read_imu, read_imu_errors, read_nav, read_std,
    write_gnss, write_imu, write_imu_errors, write_nav, write_std,
)

__all__ = [
    "read_gnss", "read_imu", "read_imu_errors", "read_nav", "read_std",
    "write_gnss", "write_imu", "write_imu_errors", "write_nav", "write_std",
]
