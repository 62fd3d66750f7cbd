"""The 3D counterpart of the planar snake on MuJoCo (no rclpy): model (the MJCF from Robot),
drive (yaw servos on the serpenoid, pitch from the grounding mask), friction (the laws by
name), engine (one run), figures (eqs 41-42, 56 and the contact figures), simulation."""

import os

# headless: no OpenGL context is needed, and looking for one costs a third of MuJoCo's import
# (setdefault: a viewer can still be asked for with MUJOCO_GL)
os.environ.setdefault("MUJOCO_GL", "disable")

__all__ = ["drive", "engine", "figures", "friction", "model", "simulation"]
