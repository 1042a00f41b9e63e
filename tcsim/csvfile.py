"""Tables as CSV files: written atomically (tcsim.atomic), read back checked, their units
beside them.

Every table tcsim writes (band.csv, report.csv, compare's and noise's tables, stability.csv,
the benchmarks') goes through :func:`write_csv`; :func:`read_csv` reads one back with its
numbers as floats. A table stays plain, so that ``pandas.read_csv`` reads its numbers as
floats; the unit of each column is beside it in <name>_units.csv (:func:`units_path`), rows
``column,unit`` (SI; ``-`` for a ratio or a count, empty for text): :func:`write_units`,
:func:`read_units` (timeseries.csv's too).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from tcsim.atomic import ResultFileError, atomic_path, write_atomic


def write_csv(rows: list, path, columns, units: dict | None = None, digits: int | None = None):
    """The rows (mappings) as CSV with ``columns`` (keys beyond them left out), written
    atomically; with ``units`` ({column: unit}, one for every column), the units table beside
    it (:func:`write_units`); ``digits``: floats with that many significant digits (None: in
    full)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if digits is not None:
        rows = [{k: f"{v:.{digits}g}" if isinstance(v, float) else v for k, v in r.items()}
                for r in rows]
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    if units is not None:
        write_units(path, {c: units[c] for c in columns})


def units_path(path) -> Path:
    """The units table of a CSV file: band.csv -> band_units.csv."""
    path = Path(path)
    return path.with_name(f"{path.stem}_units.csv")


def write_units(path, units: dict):
    """Write {column: unit} beside the CSV file ``path`` (atomically)."""
    write_atomic(units_path(path),
                 "column,unit\n" + "".join(f"{c},{u}\n" for c, u in units.items()))


def read_units(path) -> dict | None:
    """{column: unit} of the CSV file ``path``, None when it has no units table beside it."""
    try:
        with open(units_path(path), newline="") as fh:
            return {row["column"]: row["unit"] for row in csv.DictReader(fh)}
    except FileNotFoundError:
        return None


_EXTRA = "(values beyond the columns)"


def read_csv(path, columns=()) -> list:
    """Rows of a table written by write_csv, numbers as floats; raises ResultFileError for a
    file without rows, without one of ``columns``, or with a row cut short or not finite
    there."""
    def value(text):
        try:
            return float(text)
        except ValueError:
            return text or None
    try:
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh, restkey=_EXTRA)
            raw = list(reader)
            head = reader.fieldnames or []
        short = [None in r.values() or _EXTRA in r for r in raw]  # a row cut or run on
        rows = [{k: value(v) for k, v in r.items() if k != _EXTRA} for r in raw]
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ResultFileError(f"{path}: not a table ({exc})") from None
    missing = [c for c in columns if c not in head]
    cut = next((n for n, (r, bad) in enumerate(zip(rows, short), 2) if bad or any(
        isinstance(r.get(c), float) and not math.isfinite(r[c]) for c in columns)), None)
    if columns and (missing or not rows or cut):
        why = (f"no column {', '.join(missing)}" if missing else "no rows" if not rows
               else f"line {cut} is cut short, too long or not finite")
        raise ResultFileError(f"{path}: not a complete table ({why}); delete it and run "
                              "again, which writes it anew")
    return rows
