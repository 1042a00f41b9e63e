"""A study's progress lines: where they go, and how their numbers read."""

from __future__ import annotations

import logging

import numpy as np

log = logging.getLogger("tcsim.study")


def progress_function(progress):
    """The function given each progress line: ``True`` prints it, ``False`` drops it, None
    sends it to the logger ``tcsim.study`` (level INFO), a callable is called with it."""
    if progress is True:
        return _print_line
    if progress is False:
        return log.debug
    if progress is None:
        return log.info
    if not callable(progress):
        raise TypeError(f"progress: expected True, False, None or a function of one line, got "
                        f"{type(progress).__name__}")
    return progress


def _print_line(line: str):
    print(line, flush=True)


def fmt(value) -> str:
    """A criterion's value in a progress line (``-`` for none)."""
    return "   -      " if value is None else f"{value:.5g}"


def short(value) -> str:
    return "None" if value is None else f"{value:.5g}"


def of_case(case) -> str:
    """`` (case, speed)`` of a named case; nothing for a study's own running condition."""
    return f" ({case.name}, {case.speed_kmh:.2f} km/h)" if case.name else ""


def duration(seconds) -> str:
    if not np.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"
