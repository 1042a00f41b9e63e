"""The files of a study's result folder, read back: run.json, best.json, time series, curves.

A result folder (see tcsim.study.runner) is self-contained: its run.json files name the
vehicle and track files copied into the folder (relative paths), so it can be moved.
"""

from __future__ import annotations

import csv
import json
import math
import platform
from pathlib import Path

from tcsim import geometry, timeseries
from tcsim.atomic import ResultFileError, atomic_path
from tcsim.units import write_table

RUNS = ("initial", "parabola", "best")  # the reference runs, runs/<label>/
# the curves a study names: its own and the families of practice, each at its own length
NAMED_CURVES = ("initial", "best", "parabola", *geometry.FAMILIES)
MODELS = "models"                       # folder of the resolved vehicle and track files


def coefficients_json(curve) -> dict:
    """{"A5": A_5, ...} of a curve, as stored in run.json, best.json and the journal
    (tcsim.geometry.coefficient_names)."""
    return geometry.coefficient_names(curve.coefficients)


def curve_of(run: dict):
    """The curve stored in a run.json or best.json (a TransitionCurve or a FamilyCurve)."""
    return geometry.curve_from_record(run)


_NUMBER, _TEXT, _MAPPING = "number", "text", "mapping"
# what report, view, simulate --curve best and the runner read of each result file
SHAPES = {
    "best.json": {"name": _TEXT, "criterion": _TEXT, "degree": (_NUMBER, None), "R": _NUMBER,
                  "H": _NUMBER, "l0": _NUMBER, "speed_kmh": _NUMBER,
                  "coefficients": (_MAPPING, None), "QF": (_NUMBER, None),
                  "QF_initial": (_NUMBER, None), "QF_parabola": (_NUMBER, None),
                  "evaluations": _NUMBER},
    # a family of practice (tcsim.geometry.record) has no degree and no coefficients
    "run.json": {"label": _TEXT, "degree": (_NUMBER, None), "R": _NUMBER, "H": _NUMBER,
                 "l0": _NUMBER, "coefficients": (_MAPPING, None), "QF": (_NUMBER, None), "status": _TEXT,
                 "speed": _NUMBER, "route": _MAPPING},
    "summary.json": {"status": _TEXT},
    # a curve alone (best.json read for its optimum: simulate, compare, export --curve best)
    "curve": {"degree": (_NUMBER, None), "R": _NUMBER, "H": _NUMBER, "l0": _NUMBER,
              "coefficients": (_MAPPING, None)},
}


def _fits(value, kind) -> bool:
    if isinstance(kind, tuple):
        return any(_fits(value, k) for k in kind)
    if kind is None:
        return value is None
    if kind == _NUMBER:
        return (isinstance(value, (int, float)) and not isinstance(value, bool)
                and math.isfinite(value))
    if kind == _MAPPING:
        return isinstance(value, dict) and all(
            not isinstance(v, (int, float)) or isinstance(v, bool) or math.isfinite(v)
            for v in value.values())
    return isinstance(value, str)


def read_json(path, shape: str | None = None) -> dict:
    """The content of a JSON result file; raises ResultFileError if it is damaged, not a
    JSON object, or (shape: a name of SHAPES, default the file's own name if it is one) lacks
    a key the readers need or holds a value of the wrong kind there (NaN and inf included)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ResultFileError(f"{path}: not a complete JSON file ({exc}); delete it and run "
                              "the study again, which derives it anew") from None
    if not isinstance(data, dict):
        raise ResultFileError(f"{path}: not a result file (a JSON {type(data).__name__}, not "
                              "an object of keys); delete it and run again")
    table = SHAPES.get(shape or path.name, {})
    for key, kind in table.items():
        if key not in data or not _fits(data[key], kind):
            what = "lacks the key" if key not in data else "holds a wrong value at"
            got = "" if key not in data else f": {_brief(data[key])}"
            raise ResultFileError(f"{path}: not a complete {shape or path.name} ({what} "
                                  f"{key!r}{got}); delete it and run again, which derives it "
                                  "anew")
    return data


def _brief(value) -> str:
    from tcsim.config import brief
    return brief(value)


def load_runs(folder) -> dict:
    """{label: (run.json content, time series or None)} of the reference runs present."""
    runs = {}
    for label in RUNS:
        info_path = Path(folder) / "runs" / label / "run.json"
        if info_path.exists():
            info = read_json(info_path)
            # a multi-case study's run.json names its reference case's time series
            ts_path = info_path.parent / info.get("timeseries", timeseries.FILENAME)
            if not isinstance(info.get("timeseries", ""), str):
                raise ResultFileError(f"{info_path}: its timeseries is not a file name")
            series = timeseries.read(ts_path) if ts_path.exists() else None
            lacking = [c for c in ("t", "s") if series is not None and c not in series]
            if lacking:
                raise ResultFileError(f"{ts_path}: not a run's time series (it lacks the "
                                      f"columns {', '.join(lacking)})")
            runs[label] = (info, series)
    return runs


def model_file(run_folder, info: dict, key: str) -> Path:
    """The vehicle or track file a run.json names (relative to the run's folder)."""
    return (Path(run_folder) / info[key]).resolve()


def versions() -> dict:
    import numpy
    import scipy

    import tcsim
    out = {"tcsim": tcsim.__version__, "numpy": numpy.__version__, "scipy": scipy.__version__,
           "python": platform.python_version()}
    try:
        import exudyn
        out["exudyn"] = exudyn.__version__
    except ImportError:
        out["exudyn"] = None
    return out


def write_csv(rows: list, path, columns, units: dict | None = None):
    """The rows as CSV (written atomically); with ``units`` ({column: unit}), the units table
    beside it (tcsim.units.write_table: <name>_units.csv)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    if units is not None:
        write_table(path, {c: units[c] for c in columns})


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
