"""The gait: the serpenoid (eqs 53-55), the grounding criteria of sec V.A-B, the lifting-pattern
family, the shape over time and the step-by-step generator."""

__all__ = ["serpenoid", "grounding", "lifting_patterns", "gait_shapes", "gait_generator"]
