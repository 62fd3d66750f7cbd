"""Recordings without ROS: the rosbag2 (MCAP) recorder with run settings, recovery of a
cut recording, reading a run back and its figures."""

__all__ = ["recorder", "recover", "bag_analysis", "run_figures"]
