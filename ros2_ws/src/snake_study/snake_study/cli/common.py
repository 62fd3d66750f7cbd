"""What the command-line tools share: one-line errors with exit code 2, and number parsing."""

import argparse
import errno
import math
import os
import signal
import sys
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, NoReturn

from snake_model.fields import add_field_arguments


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {one_line(message)}\n")
        raise SystemExit(2)


def one_line(text: str) -> str:
    """``text`` with every unprintable character (newlines in a path, too) escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def add_energy_reading(parser: argparse.ArgumentParser) -> None:
    """``--energy-reading joint|motor`` (default joint): which reading of eq 41 the energies
    use (snake_model.energy). For simulate, sweep and optimize."""
    add_field_arguments(parser, ("energy_reading",))


def add_friction(parser: argparse.ArgumentParser) -> None:
    """``--friction viscous|coulomb`` (default viscous, the paper's law), Coulomb's
    ``--slip-speed`` (snake_model.physics.friction) and ``--integrator
    rk4|implicit|set-valued`` (physics.implicit, Coulomb only; none given: the law's,
    snake_model.fields.run_integrator). For simulate, sweep and optimize."""
    add_field_arguments(parser, ("friction", "slip_speed", "integrator"))


def friction_options(parser: Parser, args: argparse.Namespace) -> dict[str, Any]:
    """The case keys of ``--friction``, ``--slip-speed`` and ``--integrator``: none for the
    viscous default (so that the cases, and their ids, are those of the tables made before the
    law was a choice), else the law, its slip speed, the integrator and its steps per period
    (``steps_per_period``: given, else the integrator's; snake_model.fields.run_integrator),
    so that every Coulomb row names how it was integrated; a bad slip speed is the parser's
    one-line error."""
    from snake_model.fields import run_integrator
    from snake_model.physics.friction import DEFAULT_LAW, check_slip_speed
    try:
        slip_speed = check_slip_speed(args.slip_speed)
    except ValueError as exc:
        parser.error(f"--{exc}")
    if args.friction == DEFAULT_LAW:
        if args.integrator not in (None, "rk4"):
            parser.error(f"--integrator {args.integrator} is for --friction coulomb only")
        return {}
    integrator, steps = run_integrator(args.friction, args.integrator,
                                       getattr(args, "steps_per_period", None))
    return {"friction": args.friction, "slip_speed": slip_speed, "integrator": integrator,
            "steps_per_period": steps}


def add_study_options(parser: argparse.ArgumentParser, defaults: Mapping[str, Any],
                      run_help: str) -> None:
    """The options sweep and optimize share: where the cases run, the robot and the run
    length, the energy reading, the progress output and the test hook ``--run``."""
    from snake_model.spec import END_LINKS
    parser.add_argument("--workers", type=int, help="local worker processes (CPU count)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="Dask scheduler address")
    add_field_arguments(parser, ("links", "periods"),
                        defaults={k: defaults[k] for k in ("links", "periods")})
    parser.add_argument("--end-links", default=defaults["end_links"],
                        help=f"end-link rule: {'|'.join(END_LINKS)} (serpenoid)")
    add_energy_reading(parser)
    add_friction(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress output")
    parser.add_argument("--run", metavar="MODULE:FUNC", help=run_help)


def run_hook(parser: argparse.ArgumentParser, spec: str | None) -> Callable[..., Any] | None:
    """The function ``--run MODULE:FUNC`` names (None without it); one error line if absent."""
    if not spec:
        return None
    import importlib

    mod, _, fn = spec.partition(":")
    try:
        return getattr(importlib.import_module(mod), fn)
    except (ImportError, AttributeError, ValueError) as exc:
        parser.error(f"--run must name an importable MODULE:FUNC; got {spec!r} ({exc})")


def run_checked(parser: Parser, action: Callable[[], int]) -> int:
    """Run ``action``; a ValueError from the model becomes the parser's one-line error;
    Ctrl-C exits 130 and a closed stdout (``| head``) exits quietly."""
    try:
        return action()
    except ValueError as exc:
        parser.error(str(exc))
    except KeyboardInterrupt:
        sys.stderr.write(f"{parser.prog}: interrupted\n")
        return 128 + signal.SIGINT
    except BrokenPipeError:
        return quiet_broken_pipe()


def quiet_broken_pipe() -> int:
    """After a reader closed our stdout: point stdout at /dev/null so the interpreter's final
    flush raises nothing, and exit like a command killed by SIGPIPE."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return 128 + signal.SIGPIPE


def writable_file(parser: Parser, option: str, path: str, make_folders: bool = False) -> Path:
    """``path`` as a file that can be created or replaced, checked before any work: not a
    folder, its folder existing (or creatable, with ``make_folders``) and writable. Else the
    parser's one-line error."""
    p = Path(path)
    if p.is_dir():
        parser.error(f"{option} must be a file path; {path!r} is a folder")
    folder = p.parent
    while make_folders and not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        parser.error(f"{option}: {str(folder)!r} {what}")
    try:  # a real probe: os.access says yes to root on read-only file systems' folders too
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".probe-"):
            pass
        if p.exists() and not os.access(p, os.W_OK):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))
    except OSError as exc:
        parser.error(f"{option}: cannot write {path!r} ({exc.strerror or exc})")
    return p


def writable_folder(parser: Parser, option: str, path: str) -> Path:
    """``path`` as a folder to write into (created if missing), checked before any work."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=p, prefix=".probe-"):
            pass
    except OSError as exc:
        parser.error(f"{option}: cannot write into {path!r} ({exc.strerror or exc})")
    return p


def float_list(text: str) -> list[float]:
    """'0.1,-0.2,0.3' -> [0.1, -0.2, 0.3]; an empty field is an error."""
    fields = text.split(",")
    try:
        values = [float(v) for v in fields]
    except ValueError:
        empty = " (empty field)" if any(not v.strip() for v in fields) else ""
        msg = f"expected comma-separated numbers, got {text!r}{empty}"
        raise argparse.ArgumentTypeError(msg) from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    return values


def strict_json(obj: Any) -> Any:
    """NaN and inf to None (null), recursively, so the output is strict JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: strict_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict_json(v) for v in obj]
    return obj


def check_scheduler(parser: Parser, address: str | None) -> None:
    """The one check of a Dask scheduler address, before any work: tcp://HOST:PORT, a host
    name or IPv4 address (or [IPv6]) and a port in [1, 65535]; else the parser's one line."""
    import re

    if address is None:
        return
    m = re.fullmatch(r"tcp://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]{0,252})):(\d{1,5})",
                     address)
    if m is None or not 1 <= int(m.group(2)) <= 65535:
        parser.error(f"--scheduler must be an address tcp://HOST:PORT (port in [1, 65535]); "
                     f"got {address!r}")
