"""`statics`: the vertical equilibrium (eqs 33-40) of one shape and grounding mask."""

import json
import sys

import numpy as np
from snake_model.fields import add_field_arguments, check_range
from snake_model.physics.robot import Robot
from snake_model.physics.statics import solve_equilibrium

from snake_study.cli.common import Parser, float_list, run_checked, strict_json


def build_parser() -> Parser:
    p = Parser(prog="statics", description="Pitch torques and normal forces of one shape.")
    p.add_argument("--phi", type=float_list, required=True,
                   help="n-1 yaw angles [rad], comma separated, each |phi| < pi/2")
    p.add_argument("--grounded", required=True, help="n characters 0/1, link 1 (head) first")
    add_field_arguments(p, ("mass", "half_length"))
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def parse_mask(text: str, n: int) -> np.ndarray:
    if len(text) != n or set(text) - {"0", "1"}:
        raise ValueError(f"grounded must be {n} characters of 0/1 (one per link, n = len(phi) + 1)"
                         f"; got {text!r} ({len(text)} characters)")
    return np.array([c == "1" for c in text])


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)

    def run() -> int:
        phi = np.array(args.phi)
        check_range("mass", args.mass)
        check_range("half_length", args.half_length)
        robot = Robot(n=phi.size + 1, m=args.mass, l=args.half_length)
        grounded = parse_mask(args.grounded, robot.n)
        eq = solve_equilibrium(phi, grounded, robot.m, robot.l, robot.g)
        out = {
            "status": eq.status,
            "reason": eq.reason,
            "p": np.where(grounded, eq.p, 0.0).tolist() if eq.solved else None,
            "tau_hat": eq.tau_hat.tolist() if eq.solved else None,
            "n_roll": eq.n_roll.tolist() if eq.solved else None,
            "f": eq.f.tolist() if eq.solved else None,
        }
        if args.json:
            print(json.dumps(strict_json(out), allow_nan=False))
        elif not eq.solved:
            print(f"infeasible: {eq.reason}")
        else:
            print(f"solved: sum(p) = {eq.p.sum():.6g} N (n m g = {robot.weight:.6g} N)")
            for name, unit in (("p", "N"), ("tau_hat", "N m"), ("n_roll", "N m"), ("f", "N")):
                print(f"  {name:8s} [{unit}] " + " ".join(f"{v:.5g}" for v in out[name]))
        return 0

    return run_checked(parser, run)


if __name__ == "__main__":
    sys.exit(main())
