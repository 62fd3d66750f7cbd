"""One case through the 3D model: the run (engine.py) and its figures (figures.py)."""

from __future__ import annotations

import numpy as np
from snake_model.engine.case import Case

from snake_mujoco.engine import Options3D, run
from snake_mujoco.figures import Result3D, contact_figures, energies


def simulate(case: Case, opts: Options3D | None = None, record: bool = False) -> Result3D:
    """Run ``case`` on MuJoCo and return its figures (with the raw record when ``record``)."""
    opts = opts or Options3D()
    rec = run(case, opts)
    return Result3D(case=case, opts=opts, energy=energies(rec, case.energy_reading),
                    contact=contact_figures(case, rec, opts), cm_start=rec.cm[0].copy(),
                    cm_end=rec.cm[-1].copy(), steps=rec.steps,
                    yaw_rms=float(np.sqrt(np.mean((rec.phi - rec.phi_ref) ** 2))),
                    run=rec if record else None)
