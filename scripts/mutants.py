"""Mutation testing of the modules that compute the study's answers (make mutants).

    python scripts/mutants.py [GROUP ...]      (GROUP: physics energy gait bag recover study,
                                                default: all of them, every function of their
                                                files; scripts/mutants.sh runs it niced.
                                                MUTANTS_NAMED=1: each group's named functions
                                                only; MUTANTS_ONLY: mutmut name globs)

Each group is a list of source files and the narrowest set of test files that should catch a
wrong answer in them. For each group a scratch copy of the packages is made (the work tree is
never touched) in the layout mutmut needs (src/<package>/..., tests/<package>/...), mutmut
(pinned in requirements.txt) mutates the group's files there and runs the tests that reach
each mutant, one child at a time. The counts go to docs/mutation.md's table by hand; this
prints them and writes runs/mutants/<group>.json (or $MUTANTS_REPORT/) with every surviving
mutant's name, and mutmut's output to <group>.log beside it.

The compiled kernels: mutmut mutates only undecorated functions, and a compiled .so would run
instead of a mutated .py. So for the physics group the scratch copy has no .so (the kernels run
as plain Python, Cython's pure-Python mode) and the function decorators of Cython's shadow
module (@cython.ccall, cfunc, inline, boundscheck, wraparound, cdivision: no-ops in plain
Python) are removed from the copy, so that the kernel functions are mutated too. Every other
group runs with the compiled kernels, as the tests do.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

# MUTANTS_ROOT: measure another checkout of the repo (e.g. the tests before a change) with
# this script's groups; its kernels' .so must be there (or the kernels run as plain Python).
ROOT = Path(os.environ.get("MUTANTS_ROOT") or Path(__file__).resolve().parents[1])
SRC = ROOT / "ros2_ws" / "src"
PACKAGES = ["snake_model", "snake_ros_common", "snake_bags", "snake_study",
            "snake_gait_controller"]

M, B, S = "snake_model", "snake_bags", "snake_study"
# the physics package in full (implicit.py, the implicit Coulomb step, is another engineer's;
# statics_osqp.py is the fallback solver's problem set-up, kernel_stamp.py the build stamp)
PHYSICS = ("dynamics", "friction", "kinematics", "tracking", "integrator", "statics",
           "statics_chain", "statics_kkt", "reference", "robot", "environments")
PHYSICS_TESTS = ("dynamics_laws", "integrator_cases", "statics_paths", "dynamics", "statics",
                 "statics_chain", "integrator",
                 "friction", "reference", "statics_certificate")
# the whole-run simulations of test_friction (10-600 s each as plain Python) and the n = 64
# cases are left out: the fast cases check the same terms
PHYSICS_PYTEST = ["-k", "not 64 and not whole_run and not converge and not viscous_is_the_default"
                  " and not serpenoid_shapes and not warm_state and not 31 and not 32"]
GROUPS: dict[str, dict[str, list[str]]] = {
    # physics: the whole physics package, the kernels run as plain Python here (see above).
    # The selection is the fast cases (five-link dynamics against positions-only references,
    # the RK4 step written out, the solver's rare paths, the statics tests at n <= 16); the
    # whole-run simulations and the n >= 31 cases are left out (seconds each as plain Python,
    # per mutant). "named" (MUTANTS_NAMED=1): the equilibrium check and the integration rule
    # only, the group of 2026-12-21.
    "physics": {
        "mutate": [f"{M}/physics/{m}.py" for m in PHYSICS],
        "tests": [f"{M}/test_{t}.py" for t in PHYSICS_TESTS],
        "pytest": PHYSICS_PYTEST,
        "named": [f"snake_model.physics.{f}__mutmut_*" for f in (
            "statics_chain.x_residual", "statics.x_equilibrium_residual", "statics.x__residual",
            "statics.x_normal_forces_from_pitch_torques", "integrator.x_rk4_weights")],
    },
    "energy": {"mutate": [f"{M}/energy.py"],
               "tests": [f"{M}/test_energy.py", f"{M}/test_energy_laws.py"]},
    # gait: the grounding rules in full (grounding, lifting_patterns, rules, serpenoid), the
    # feasibility pre-screen included (test_feasibility_cases: a recording solver, n = 8)
    "gait": {"mutate": [f"{M}/gait/{m}.py" for m in
                        ("grounding", "lifting_patterns", "rules", "serpenoid")],
             "tests": [f"{M}/test_{t}.py" for t in
                       ("grounding", "lifting_patterns", "pattern_geometry", "serpenoid",
                        "gait_rules_cases", "feasibility_cases")],
             "named": [f"snake_model.gait.{f}__mutmut_*" for f in (
                 "grounding.x_*", "lifting_patterns.xǁLiftingPatternǁ*",
                 "lifting_patterns.x_paper_pattern", "rules.x*", "serpenoid.x_*")]},
    # Left out of the selections: the plots and the CLIs (seconds each, per mutant: they draw
    # figures and check no values the others miss) and the recorder killed mid-run (a child
    # writing 4,000 messages; the byte-level recover tests cover what it checks of recover.py).
    # bag, study, gait: 700-1,400 mutants each, 5-60 min a group on this machine. By default
    # every function of the group's files; MUTANTS_NAMED=1: the functions that compute the
    # figures the issue names ("named", mutant-name patterns).
    "bag": {"mutate": [f"{B}/bag_analysis.py", f"{B}/run_figures.py", f"{B}/recorder.py"],
            "tests": [f"{B}/test_{t}.py" for t in ("bag_analysis", "bag_readings", "recorder",
                                                    "run_figures_cases", "recorder_cases",
                                                    "bag_readers_cases", "bag_series_cases",
                                                    "bag_rare_cases")],
            "pytest": ["-k", "not plot and not test_cli"],
            "named": [f"snake_bags.{f}__mutmut_*" for f in (
                "bag_analysis.x__yaw_of", "bag_analysis.x__odom", "bag_analysis.x__interp",
                "bag_analysis.x__held", "bag_analysis.x__masks", "bag_analysis.x__joint_index",
                "bag_analysis.x__settings", "bag_analysis.x__law", "bag_analysis.x__faults",
                "bag_analysis.x__as_float", "bag_analysis.x__stamp",
                "run_figures.x_*", "recorder.x*")]},
    "recover": {"mutate": [f"{B}/recover.py"],
                "tests": [f"{B}/test_recover.py", f"{B}/test_recover_counts.py"],
                "pytest": ["-k", "not killed_recording"]},
    "study": {"mutate": [f"{S}/fronts.py", f"{S}/pareto.py"],
              "tests": [f"{S}/test_fronts.py", f"{S}/test_pareto.py",
                        f"{S}/test_fronts_data.py", f"{S}/test_study_cases.py"],
              # by node id: -k "not test_cli" would deselect test_clip_* too (substring)
              "pytest": ["--deselect", "tests/snake_study/test_fronts.py::test_cli",
                         "--deselect", "tests/snake_study/test_fronts.py::test_report_and_plots"],
              "named": [f"snake_study.{f}__mutmut_*" for f in (
                  "fronts.x_analyse", "fronts.x_merge_bands", "fronts.x__clip",
                  "fronts.x__coverage", "fronts.x_front_of", "fronts.x_points",
                  "pareto.x_efficiency_gain", "pareto.x_pareto_front", "pareto.x__overlap")]},
}
# The scratch copy's packages only: their installed copies (ros2_ws/install/<package>, on
# PYTHONPATH) must not shadow them; the rest (snake_msgs, the venv's ROS) stays.
ENV = dict(os.environ)
ENV["PYTHONPATH"] = os.pathsep.join(
    p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep)
    if p and not any(f"/install/{pkg}/" in p for pkg in PACKAGES))
CYTHON_DECORATOR = re.compile(
    r"^\s*@cython\.(ccall|cfunc|cclass|inline|boundscheck|wraparound|cdivision)\b.*\n", re.M)


def scratch_tree(group: str, dest: Path) -> list[str]:
    """The scratch copy for ``group``; returns the test files that exist."""
    spec = GROUPS[group]
    if dest.exists():
        shutil.rmtree(dest)
    (dest / "src").mkdir(parents=True)
    pure = group.startswith("physics")
    skip = ["__pycache__", "*.c", "*.egg-info"] + (["*.so", "*.build.json"] if pure else [])
    for pkg in PACKAGES:
        shutil.copytree(SRC / pkg / pkg, dest / "src" / pkg,
                        ignore=shutil.ignore_patterns(*skip))
        if (SRC / pkg / "test").is_dir():
            shutil.copytree(SRC / pkg / "test", dest / "tests" / pkg,
                            ignore=shutil.ignore_patterns("__pycache__"))
    # the message definitions, where the tests and bag_analysis look for them (parents[2])
    shutil.copytree(SRC / "snake_msgs" / "msg", dest / "snake_msgs" / "msg")
    if pure:
        for path in (dest / "src" / M / "physics").glob("*.py"):
            path.write_text(CYTHON_DECORATOR.sub("", path.read_text()))
    tests = [f"tests/{t}" for t in spec["tests"] if (dest / "tests" / t).exists()]
    test_dirs = sorted({str(Path(t).parent) for t in tests})
    ini = ("[tool.pytest.ini_options]\npythonpath = " + json.dumps(["src", *test_dirs]) + "\n"
           'addopts = "-p no:cacheprovider"\ntimeout = 600\n'
           'markers = ["slow", "ros", "integration", "ros_in_process"]\n\n')
    (dest / "pyproject.toml").write_text(
        ini + "[tool.mutmut]\n"
        'source_paths = ["src"]\n'
        f"only_mutate = {json.dumps(['src/' + m for m in spec['mutate']])}\n"
        f"pytest_add_cli_args_test_selection = {json.dumps(tests)}\n"
        f"pytest_add_cli_args = {json.dumps(['-q', '-x', *spec.get('pytest', [])])}\n"
        'also_copy = ["snake_msgs"]\n'
        # a mutant that loops forever (merge_bands' while) is cut at 5x its tests' time, not
        # mutmut's 15x: minutes each on a loaded machine; reported apart from the killed ones
        "timeout_multiplier = 5.0\ntimeout_constant = 5.0\n"
        "use_git_change_detection = false\n")
    return tests


def only(group: str) -> list[str]:
    """The group's mutant-name patterns (none: every mutant of its files, the default):
    MUTANTS_ONLY (space-separated mutmut name globs) narrows a run to some functions;
    MUTANTS_NAMED=1 takes the group's named functions ("named", the shorter runs)."""
    if os.environ.get("MUTANTS_ONLY"):
        return os.environ["MUTANTS_ONLY"].split()
    if os.environ.get("MUTANTS_NAMED") == "1":
        return GROUPS[group].get("named", [])
    return []


def counts(dest: Path) -> dict:
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"],
                         cwd=dest, capture_output=True, text=True, env=ENV)
    status: dict[str, list[str]] = {}
    for line in out.stdout.splitlines():
        if ":" in line:
            name, st = line.rsplit(":", 1)
            status.setdefault(st.strip(), []).append(name.strip())
    return status


def main(argv: list[str]) -> int:
    groups = argv or list(GROUPS)
    base = Path(os.environ.get("MUTANTS_DIR", "/tmp/snake-mutants"))
    report = Path(os.environ.get("MUTANTS_REPORT")
                  or Path(__file__).resolve().parents[1] / "runs" / "mutants")
    report.mkdir(parents=True, exist_ok=True)
    failed = False
    for group in groups:
        dest = base / group
        tests = scratch_tree(group, dest)
        t0 = time.monotonic()
        # Children the tests start (a killed recorder, a sweep) import the mutated code too.
        # mutants/src is made (empty) beforehand: Python caches "no finder" for a sys.path
        # entry missing at start-up, which would hide mutmut's own entry for it.
        (dest / "mutants" / "src").mkdir(parents=True, exist_ok=True)
        env = {**ENV, "PYTHONPATH": os.pathsep.join(
            [str(dest / "mutants" / "src"), *ENV["PYTHONPATH"].split(os.pathsep)]).rstrip(":")}
        with open(report / f"{group}.log", "w") as log:
            run = subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", "1",
                                  *only(group)],
                                 cwd=dest, stdout=log, stderr=subprocess.STDOUT, env=env)
        status = counts(dest)
        if only(group):  # the mutants outside the patterns were not run
            status.pop("not checked", None)
        n = {k: len(v) for k, v in status.items()}
        # a timeout is a caught mutant, and so is a "segfault": mutmut's name for a child it
        # had to SIGKILL after its CPU limit (an endless loop that allocates) or that crashed
        killed = n.get("killed", 0) + n.get("timeout", 0) + n.get("segfault", 0)
        total = sum(n.values())
        summary = {"group": group, "tests": tests, "only": only(group),
                   "seconds": round(time.monotonic() - t0),
                   "counts": n, "killed_or_timeout": killed, "total": total,
                   "survived": status.get("survived", []),
                   "no_tests": status.get("no tests", []), "rc": run.returncode}
        (report / f"{group}.json").write_text(json.dumps(summary, indent=1) + "\n")
        print(f"[mutants] {group}: {killed}/{total} killed {n} in {summary['seconds']} s"
              + ("" if run.returncode == 0 else f" (mutmut exit {run.returncode}: see "
                 f"{report / (group + '.log')})"), flush=True)
        if set(n) <= {"not checked"}:
            print(f"[mutants] {group}: FAILED, no mutant was run: the tests do not pass in the "
                  f"scratch copy {dest} (see the log)", file=sys.stderr)
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
