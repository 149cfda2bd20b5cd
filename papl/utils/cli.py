"""Command-line values the scripts share: a clear error that names the flag, never a stack trace."""
from __future__ import annotations

import math


def numbers(text: str, flag: str) -> list[float]:
    """``"a,b,c"`` -> [a, b, c], finite numbers; a ValueError names ``flag`` and what is wrong."""
    try:
        out = [float(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"{flag} takes comma-separated numbers, got {text!r}") from None
    if not out or not all(math.isfinite(v) for v in out):
        raise ValueError(f"{flag} takes finite numbers, got {text!r}")
    return out
