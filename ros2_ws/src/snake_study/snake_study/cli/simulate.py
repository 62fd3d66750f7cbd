"""`simulate`: one offline simulation of a gait, printed as a summary or JSON."""

import json
import sys

import numpy as np
from snake_model.engine.simulation import Case, Result, simulate
from snake_model.fields import FIELDS, add_field_arguments, check_input
from snake_model.physics.environments import environment
from snake_model.physics.friction import UNITS

from snake_study.cli.common import (
    Parser,
    add_energy_reading,
    add_friction,
    friction_options,
    run_checked,
    strict_json,
    writable_file,
)


def build_parser() -> Parser:
    p = Parser(prog="simulate", description="Simulate one snake-robot gait offline (paper sec V).")
    add_field_arguments(p, ("gait", "alpha", "omega", "c_xo", "c_yo", "env", "T", "links",
                            "periods", "end_links", "k_phi", "steps_per_period"),
                        required=("gait", "alpha", "omega"),
                        defaults={"c_xo": None, "c_yo": None, "env": None, "k_phi": None},
                        notes={"k_phi": "default per gait"})
    add_energy_reading(p)
    add_friction(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", metavar="FILE.npz", help="write the time series to this .npz file")
    add_field_arguments(p, ("engine",))
    add_mujoco_options(p)
    return p


ENGINES = FIELDS["engine"].choices


def add_mujoco_options(p: Parser) -> None:
    """The 3D model's options (snake_mujoco; used with --engine mujoco only). ``--friction``
    is both engines': under coulomb the 3D model uses MuJoCo's pair friction."""
    g = p.add_argument_group("3D model (--engine mujoco; docs/model.md, the 3D section)")
    g.add_argument("--dt", type=float, help="MuJoCo time step [s] (1e-3)")
    g.add_argument("--timeconst", type=float, help="contact time constant [s] (2e-3)")
    g.add_argument("--lift-height", type=float, help="lift height h of lifted links [m] (0.005)")
    g.add_argument("--transition", type=float, help="rise and descent time [s] (0.1)")
    g.add_argument("--mu", type=float, nargs=2, metavar=("MU_X", "MU_Y"),
                   help="coulomb coefficients along and across a link (c_xo, c_yo times 1 m/s)")


def mujoco_options(args):
    """snake_mujoco's Options3D from the command line (its defaults where none is given)."""
    from snake_mujoco.engine import options_from
    return options_from(friction=args.friction, dt=args.dt, timeconst=args.timeconst,
                        lift_height=args.lift_height, transition=args.transition, mu=args.mu)


def case_from_args(parser: Parser, args) -> Case:
    if args.engine != "mujoco":
        for name in ("dt", "timeconst", "lift_height", "transition", "mu"):
            if getattr(args, name) is not None:
                parser.error(f"--{name.replace('_', '-')} applies to --engine mujoco only")
    if args.env is not None:
        c_xo, c_yo = environment(args.env)
        if (args.c_xo is not None and args.c_xo != c_xo) or (
            args.c_yo is not None and args.c_yo != c_yo
        ):
            parser.error(f"--env {args.env} sets (c_xo, c_yo) = ({c_xo}, {c_yo}); "
                         "do not give other --c-xo/--c-yo with it")
    elif args.c_xo is None or args.c_yo is None:
        parser.error("give --c-xo and --c-yo (both > 0 s/m), or --env a..h")
    else:
        c_xo, c_yo = args.c_xo, args.c_yo
    unit = " s/m" if args.friction == "viscous" else ""  # coulomb: coefficients
    for name, value, name_unit in (("c_xo", c_xo, unit), ("c_yo", c_yo, unit),
                                   ("omega", args.omega, None)):
        try:
            check_input(name, value, name_unit)  # the table's range, as the graph's
        except ValueError as exc:
            parser.error(str(exc))
    friction_options(parser, args)  # --slip-speed checked: one line naming it
    return Case(args.gait, args.alpha, args.omega, c_xo, c_yo, T=args.T, links=args.links,
                periods=args.periods, end_links=args.end_links, k_phi=args.k_phi,
                steps_per_period=args.steps_per_period, energy_reading=args.energy_reading,
                friction=args.friction, slip_speed=args.slip_speed,
                integrator=args.integrator)


def format_summary(result: Result) -> str:
    s, c = result.summary(), result.case
    share = 100.0 * s["E_pitch_ratio"]
    return "\n".join([
        f"{c.gait}  alpha={c.alpha:g} rad  omega={c.omega:g} rad/s  T={c.T:g}  n={c.links}  "
        f"{c.friction} (c_xo, c_yo)=({c.c_xo:g}, {c.c_yo:g}) {UNITS[c.friction]}  "
        f"{c.periods:g} periods  "
        f"end links: {c.end_links}",
        f"  speed       {s['speed']:.6g} m/s",
        f"  efficiency  {s['efficiency']:.6g} m/J",
        f"  E_total     {s['E_total']:.6g} J  (E_yaw {s['E_yaw']:.6g} J, "
        f"E_pitch {s['E_pitch']:.6g} J, pitch share {share:.1f} %)",
        f"  reading     {s['energy_reading']}: yaw work {s['E_yaw_work']:.6g} J, yaw heat "
        f"{s['E_yaw_heat']:.6g} J, pitch heat {s['E_pitch_heat']:.6g} J",
        f"  distance    {s['distance']:.6g} m in {s['t_end']:.6g} s",
        f"  steps       {s['steps']} ({s['infeasible_steps']} infeasible)  status {s['status']}",
        *([f"  integrator  {c.integrator}, "
           + (f"steps at most T/{c.steps_per_period}" if c.integrator == "rk4"
              else f"T/{c.steps_per_period}")
           + ("" if c.integrator == "set-valued" else f", slip speed {c.slip_speed:g} m/s")]
          if c.environment.coulomb else []),
    ])


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)

    def run() -> int:
        case = case_from_args(parser, args)
        if args.out is not None:
            if not args.out.endswith(".npz"):
                parser.error(f"--out must name a .npz file; got {args.out!r}")
            writable_file(parser, "--out", args.out)
        if args.engine == "mujoco":
            from snake_mujoco.simulation import format_3d
            from snake_mujoco.simulation import simulate as simulate_3d
            result = simulate_3d(case, mujoco_options(args), record=args.out is not None)
            text = format_summary(result) + "\n" + format_3d(result)
        else:
            result = simulate(case, record=args.out is not None)
            text = format_summary(result)
        if args.out:
            with open(args.out, "wb") as f:  # exactly this path (numpy adds .npz to names)
                np.savez_compressed(f, **result.series)
        summary = strict_json(result.summary())
        print(json.dumps(summary, allow_nan=False) if args.json else text, flush=True)
        if result.status == "non-finite":
            sys.stderr.write("simulate: error: the simulation gave non-finite figures\n")
            return 1
        return 0

    return run_checked(parser, run)


if __name__ == "__main__":
    sys.exit(main())
