"""The offline engine: one checked case, its simulation, its figures; one control step
integrated (control_step), which the simulator node drives."""

__all__ = ["case", "result", "simulation", "control_step"]
