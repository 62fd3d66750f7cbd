"""One case through the 3D model: the run (engine.py) and its figures (figures.py)."""

from __future__ import annotations

from typing import Any

import numpy as np
from snake_model.engine.case import Case

from snake_mujoco.engine import Options3D, options_from, run
from snake_mujoco.figures import Result3D, contact_figures, energies


def format_3d(result: Result3D) -> str:
    """The 3D lines of `simulate --engine mujoco`'s summary, after the planar engine's."""
    s = result.summary()
    return "\n".join([
        f"  3D model    MuJoCo {s['mujoco_version']}, friction {s['friction']}, "
        f"dt {s['dt']:.3g} s, "
        f"contact time constant {s['timeconst']:.3g} s, lift {1e3 * s['lift_height']:.3g} mm "
        f"over {s['transition']:.3g} s",
        f"  pitch work  {s['E_pitch_work']:.6g} J of E_pitch (eq 41's mechanical term)",
        f"  normal p    RMS {s['p_rms_error']:.3g} m g from the planar equilibrium "
        f"({s['p_rms_error_settled']:.3g} m g outside the lift transitions); "
        f"sum off n m g by up to {100 * s['p_sum_error']:.3g} %",
        f"  clearance   lifted links {1e3 * s['clearance_min']:.3g} mm lowest, "
        f"{1e3 * s['clearance_mean']:.3g} mm mean; lifted in contact "
        f"{100 * s['lifted_touching']:.3g} % of the time",
        f"  slip        grounded links {s['slip_rms']:.3g} m/s RMS; yaw tracking "
        f"{s['yaw_tracking_rms']:.2g} rad RMS",
    ])


def simulate(case: Case, opts: Options3D | None = None, record: bool = False) -> Result3D:
    """Run ``case`` on MuJoCo and return its figures (with the raw record when ``record``)."""
    opts = opts or Options3D()
    rec = run(case, opts)
    return Result3D(case=case, opts=opts, energy=energies(rec, case.energy_reading),
                    contact=contact_figures(case, rec, opts), cm_start=rec.cm[0].copy(),
                    cm_end=rec.cm[-1].copy(), steps=rec.steps,
                    yaw_rms=float(np.sqrt(np.mean((rec.phi - rec.phi_ref) ** 2))),
                    run=rec if record else None)


def simulate_summary(engine: str = "mujoco", friction: str = "viscous",
                     **case: Any) -> dict[str, Any]:
    """The `simulate --engine mujoco --json` figures of one case given as Case keywords (the
    sweep's runner; the 3D options at their defaults but the friction law)."""
    if engine != "mujoco":
        raise ValueError(f"engine must be mujoco here; got {engine!r}")
    return simulate(Case(**case), options_from(friction=friction)).summary()
