"""The numbers of the command line (``tcsim``), declared as the study keys are
(tcsim.config.Key: type, default, text, unit, range), and their argparse type."""

from __future__ import annotations

import argparse


def _numbers():
    """Every number the command line takes, declared as the study keys are (type, default,
    unit, range; tcsim.config.Key)."""
    from tcsim.config import Key
    from tcsim.study.cases import CASE_KEYS
    from tcsim.study.errors import MAX_WORKERS
    from tcsim.study.schema import SCHEMA
    speed = CASE_KEYS["speed_kmh"]
    return {
        "--max-evals": SCHEMA["optimizer"]["i_lim"],
        "--workers": Key(int, 1, "processes side by side", "", 1, MAX_WORKERS),
        "--lowpass-hz": Key(float, 10.0, "cut-off of the low-passed QF1 column", "Hz", 0.0,
                            1000.0, lo_open=True),
        "--speed": Key(float, None, "speed", "km/h", speed.lo, speed.hi),
        "stability --speed": Key(float, None, "speed of a stability run (a nonlinear run of "
                                 "200 m below 10 km/h is minutes of simulated time)", "km/h",
                                 10.0, speed.hi),
        "--step": Key(float, 1e-3, "noise: step along the unit direction (coefficient units)",
                      "", 1e-9, 0.1),
        "--points": Key(int, 4, "noise: steps each way", "", 2, 1000),
        # stability's (their defaults are tcsim.stability's own)
        "--length": Key(float, None, "stability: run per disturbance", "m", 0.0, 1e4,
                        lo_open=True),
        "--linear-step": Key(float, None, "stability: speed step of the linear analysis",
                             "km/h", 0.1, 50.0),
        "--small-mm": Key(float, None, "stability: small disturbance", "mm", 0.0, 20.0,
                          lo_open=True),
        "--large-mm": Key(float, None, "stability: large disturbance", "mm", 0.0, 20.0,
                          lo_open=True),
    }


NUMBERS = {}  # filled on first use: _numbers()


def option_number(option: str):
    """argparse type: a number of the option's key, within its range."""
    def parse(text: str):
        from tcsim.config import check_value
        NUMBERS or NUMBERS.update(_numbers())
        spec, problems = NUMBERS[option], []
        try:
            value = float(text) if spec.kind is float else int(text)
        except ValueError:
            try:
                value = float(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"expected a number, got {text[:100]!r}"
                                                 ) from None
        checked = check_value(spec, value, ("", option), problems)
        if checked is None:
            raise argparse.ArgumentTypeError(problems[0][2].replace(f" ({spec.doc})", "")
                                             + f" ({spec.doc})")
        return checked
    return parse
