"""pandas tables of a study's results (pandas is needed only here, and only when asked for).

:func:`evaluations_frame` turns the journal's records (evaluations.jsonl, StudyResult.evaluations)
into one row per evaluation, the units in ``frame.attrs["units"]``.
"""

from __future__ import annotations

from tcsim.geometry import coefficient_names
from tcsim.objectives import CRITERION_UNITS

# record keys kept as columns, in this order: (key, unit)
_COLUMNS = (("i", "-"), ("status", ""), ("reason", ""), ("phi", None), ("penalty", None),
            ("weight", "-"), ("violation", "-"), ("simulated", ""), ("wall_time", "s"))


def _pandas():
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("tcsim's tables need pandas: pip install pandas") from None
    return pd


def evaluations_frame(records: list, criterion: str):
    """One row per evaluation: i, status, reason, the criterion (its value, None where no
    simulation gave one), phi (penalized), penalty, weight, violation, simulated, wall_time,
    the coefficients A_j, each condition's violation (``constraint_<name>``) and, in a
    multi-case study, each case's value (``case_<name>``)."""
    pd = _pandas()
    unit = CRITERION_UNITS.get(criterion, "?")
    rows, units = [], {criterion: unit}
    for r in records:
        row = {"i": r.get("i"), "status": r.get("status"), "reason": r.get("reason"),
               criterion: r.get("QF")}
        row.update({k: r.get(k) for k, _ in _COLUMNS[3:]})
        for name, a in coefficient_names(r.get("coefficients") or {}).items():  # "5": older
            row[name] = a
            units[name] = "-"  # the paper's A_j are dimensionless (3.1)
        for name, v in (r.get("constraints") or {}).items():
            row[f"constraint_{name}"] = v
            units[f"constraint_{name}"] = "-"
        for name, v in (r.get("cases") or {}).items():
            row[f"case_{name}"] = v
            units[f"case_{name}"] = unit
        rows.append(row)
    frame = pd.DataFrame(rows)
    units.update({k: (u if u is not None else unit) for k, u in _COLUMNS})
    frame.attrs["units"] = {k: units[k] for k in frame.columns if k in units}
    return frame
