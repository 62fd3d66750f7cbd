"""The probe values of a range check, shared by the field-table tests of every package."""

from __future__ import annotations

import math

from snake_model.fields import Range


def edges(r: Range, kind: type) -> list:
    """The values at and just beyond each finite end of ``r``, and just inside it."""
    out = []
    for end, inward in ((r.lo, math.inf), (r.hi, -math.inf)):
        if end is None:
            continue
        if kind is int:
            step = 1 if inward > 0 else -1
            out += [end, end - step, end + step]
        else:
            out += [end, math.nextafter(end, -inward), math.nextafter(end, inward)]
    return out
