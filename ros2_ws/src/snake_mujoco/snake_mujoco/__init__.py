"""The 3D counterpart of the planar snake on MuJoCo (no rclpy): model (the MJCF from Robot),
drive (yaw servos on the serpenoid, pitch from the grounding mask), friction (the laws by
name), engine (one run), figures (eqs 41-42, 56 and the contact figures), simulation."""

__all__ = ["drive", "engine", "figures", "friction", "model", "simulation"]
