"""What the command-line tools share: one-line errors with exit code 2, and number parsing."""

import argparse
import math
import sys
from collections.abc import Callable
from typing import Any, NoReturn


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def run_checked(parser: Parser, action: Callable[[], int]) -> int:
    """Run ``action``; a ValueError from the model becomes the parser's one-line error."""
    try:
        return action()
    except ValueError as exc:
        parser.error(str(exc))


def float_list(text: str) -> list[float]:
    """'0.1,-0.2,0.3' -> [0.1, -0.2, 0.3]."""
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        msg = f"expected comma-separated numbers, got {text!r}"
        raise argparse.ArgumentTypeError(msg) from None


def strict_json(obj: Any) -> Any:
    """NaN and inf to None (null), recursively, so the output is strict JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: strict_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict_json(v) for v in obj]
    return obj
