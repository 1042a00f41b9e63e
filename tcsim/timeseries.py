"""timeseries.csv: a run's time series, numbers at full precision, and the unit of every column.

timeseries.csv is a plain CSV that ``pandas.read_csv`` reads as floats: row 1 holds the column
names, then one row per sample, each number as Python's float repr (the shortest text that reads
back as the same float), so a series read back is the one written, bit for bit. The units (SI; ``-`` for a ratio or a count) are beside it
in timeseries_units.csv (rows: column, unit). Folders written before 2026-12-16 hold the units
as row 2 of timeseries.csv; :func:`read` and :func:`units` read both. The columns are those of
tcsim.simulate's module docstring.
"""

from __future__ import annotations

import csv
import re

import numpy as np

from tcsim.atomic import ResultFileError, write_atomic
from tcsim.csvfile import read_units, write_units

FILENAME = "timeseries.csv"
UNITS_FILENAME = "timeseries_units.csv"  # beside it: column, unit

# (pattern of column names, unit), first match wins
_UNITS = (
    (r"t", "s"), (r"s", "m"), (r"v", "m/s"),
    (r"body_(y|z)(_plan)?", "m"), (r"body_vy", "m/s"), (r"body_ay.*", "m/s^2"),
    (r"body_jy.*", "m/s^3"), (r"body_roll", "rad"),
    (r"ws\d_(y|z)", "m"), (r"ws\d_ay", "m/s^2"), (r"ws\d_spin", "rad/s"),
    (r"bogie\d_(y|z)", "m"), (r"bogie\d_ay", "m/s^2"), (r"bogie\d_(roll|yaw)", "rad"),
    (r"[QY]\d[LR]", "N"), (r"(xi|eta)_.*", "-"), (r"spin_.*", "1/m"), (r"gamma(_max)?_.*", "rad"),
    (r"ncontacts_.*", "-"), (r"dy_.*", "m"), (r"speed_force", "N"),
    (r"(rail_z|track_y)_.*", "m"),
)


def unit(column: str, table=_UNITS) -> str:
    """The unit of a time-series column, or of a key of another (pattern, unit) table (``?``
    for a name the table does not know)."""
    for pattern, name in table:
        if re.fullmatch(pattern, column):
            return name
    return "?"


def write(path, series: dict):
    """Write the columns of ``series`` (name -> array) to ``path`` and their units beside it."""
    names = list(series)
    data = np.column_stack([np.asarray(series[n], dtype=float) for n in names])
    # Python's float repr: the shortest text that reads back bit for bit, always with a point
    # or an exponent, so that pandas reads every column as floats (%.17g writes 5 for 5.0)
    lines = [",".join(names)] + [",".join(map(repr, row)) for row in data.tolist()]
    write_atomic(path, "\n".join(lines) + "\n")
    write_units(path, {n: unit(n) for n in names})


def read(path) -> dict:
    """Columns of a timeseries.csv (name -> float array); a units row, if there, is skipped;
    raises ResultFileError for a file that is not such a table (garbled, cut short)."""
    try:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
        names, rows = rows[0], rows[1:]
        if rows and not _numeric(rows[0][0]):
            rows = rows[1:]
        bad = next((n for n, row in enumerate(rows, 1) if len(row) != len(names)), None)
        if bad is not None or not rows or not names or _numeric(names[0]):
            raise ValueError("no header row" if not names or _numeric(names[0]) else
                             "no rows" if not rows else
                             f"data row {bad} has {len(rows[bad - 1])} values, not {len(names)}")
        values = np.array(rows, dtype=float).reshape(-1, len(names))
    except (ValueError, IndexError, UnicodeDecodeError, csv.Error) as exc:
        raise ResultFileError(f"{path}: not a complete time series table ({exc}); delete the "
                              "run's folder and run again, which simulates it anew") from None
    return {name: values[:, k] for k, name in enumerate(names)}


def units(path) -> dict:
    """{column: unit} of a timeseries.csv: its units file, else its units row (older folders),
    else the table of this module."""
    beside = read_units(path)
    if beside is not None:
        return beside
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        names, second = next(reader), next(reader, [])
    if second and not _numeric(second[0]):
        return dict(zip(names, second))
    return {name: unit(name) for name in names}


def _numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
