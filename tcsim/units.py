"""Speed units, and the units table beside a CSV file.

tcsim computes in m/s; km/h is only what users read and write (the ``speed_kmh`` keys,
``--speed KMH``, tables, figures and messages).

A CSV table tcsim writes (timeseries.csv, band.csv, compare's --out, noise.csv) stays a plain
table that ``pandas.read_csv`` reads as numbers; the unit of each column is beside it in
<name>_units.csv, rows ``column,unit`` (SI; ``-`` for a ratio or a count, empty for text):
:func:`write_table`, :func:`read_table`.
"""

import csv
from pathlib import Path

KMH_PER_MS = 3.6  # 1 m/s = 3.6 km/h (3600 s/h / 1000 m/km)


def ms(speed_kmh: float) -> float:
    """A speed in m/s from km/h."""
    return speed_kmh / KMH_PER_MS


def kmh(speed_ms: float) -> float:
    """A speed in km/h from m/s."""
    return speed_ms * KMH_PER_MS


def table_path(path) -> Path:
    """The units table of a CSV file: timeseries.csv -> timeseries_units.csv."""
    path = Path(path)
    return path.with_name(f"{path.stem}_units.csv")


def write_table(path, units: dict):
    """Write {column: unit} beside the CSV file ``path`` (atomically)."""
    from tcsim.atomic import write_atomic
    write_atomic(table_path(path), "column,unit\n" + "".join(f"{c},{u}\n" for c, u in units.items()))


def read_table(path) -> dict | None:
    """{column: unit} of the CSV file ``path``, None when it has no units table beside it."""
    try:
        with open(table_path(path), newline="") as fh:
            return {row["column"]: row["unit"] for row in csv.DictReader(fh)}
    except FileNotFoundError:
        return None
