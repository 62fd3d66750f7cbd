"""Kernel objects and cached matrices made afresh for a test."""

from __future__ import annotations


def clear_kernel_caches() -> None:
    """Empty the Dynamics cache (dynamics_of) and the kinematics' lru caches, which would
    otherwise hand a test objects made before it (under make mutants: in the parent process,
    by the unmutated code)."""
    from snake_model.physics import dynamics, kinematics
    dynamics._CACHE.clear()
    for f in (kinematics.K_matrix, kinematics.J_phi_theta, kinematics.J_q_qbar,
              kinematics.K_mean):
        f.cache_clear()
