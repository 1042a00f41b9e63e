"""Curves against set-ups: one simulation per (study file, curve), read with every jerk measure.

The optimizer sees one number per run (its study's criterion and measure). To find out why a
result differs from the paper, the same curve is run under other set-ups (study files that
differ in the vehicle file, the track file, ...) and each run is read with each measure:

    python -m tcsim.study compare studies/route01.yaml studies/experiments/route01_rigid.yaml \\
        --curve initial --curve parabola --curve "paper_5.1:A5=-0.0138591;A4=0.0698105;A3=0.0732425"

Nothing is written but the table (``--out``); with ``--keep-runs DIR`` the runs are kept (with
their Exudyn solution files) in DIR/<study>/<curve label>/ and reused when the study and curve
are unchanged, so a rerun only recomputes the table.

With ``--speed KMH`` (repeatable) each curve runs at each speed instead, the TC keeping the
study's length, and each row holds the study's own criterion and every named criterion
(:data:`tcsim.study.criteria.SPEED_COLUMNS`): how a curve fares across the speeds a line carries. With
``--keep-runs DIR`` those runs are kept (time series, no solution file) in
DIR/<study>/<curve label>/v<speed>/.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

from tcsim import geometry, timeseries
from tcsim.csvfile import write_csv
from tcsim.objectives import MEASURES, quality_function
from tcsim.study.criteria import SPEED_COLUMNS, speed_rows, speed_units
from tcsim.study.evaluator import Evaluator
from tcsim.study.folder import NAMED_CURVES, named_curve
from tcsim.study.progress import reporter
from tcsim.study.study import Study
from tcsim.units import ms

COLUMNS = (["study", "curve", "l0", "status"]
           + [f"QF1_{m}" for m in MEASURES] + ["QF1_felt_lowpass", "TC_share_QF1_felt"]
           + [f"QF2_{m}" for m in MEASURES] + ["ws2_arc_amplitude_mm", "wall_time"])
UNITS = dict({c: "m/s^3" for c in COLUMNS if c.startswith(("QF1_", "QF2_"))}, study="", curve="",
             l0="m", status="", TC_share_QF1_felt="-", ws2_arc_amplitude_mm="mm", wall_time="s")

_COEFFICIENT = re.compile(r"^\s*A(\d+)\s*=\s*(\S+)\s*$")
_NAME = re.compile(r"[A-Za-z0-9][\w.+-]*")
# printed coefficients are rounded: g(1) = 1 to about their last digit, made exact here; a
# larger gap is a different curve, not a rounding
_NORMALIZATION_TOLERANCE = 1e-4


def parse_curve(spec: str, study: Study) -> tuple[str, geometry.TransitionCurve]:
    """(label, curve) of a --curve value: initial, parabola, best, a family of practice
    (clothoid, cosine, sine, helmert, bloss, viennese: at its own length), or coefficients
    "A5=...;A4=...;A3=..." of a curve of the study's degree, R, H and l0 (normalized), which
    may be named: "paper_5.1:A5=...;A4=...;A3=..."; raises ValueError saying what is wrong."""
    name, colon, rest = spec.partition(":")
    if colon:
        if not _NAME.fullmatch(name):
            raise ValueError(f"--curve {spec!r}: a curve's name is letters, digits and ._+- "
                             "(not starting with . or -)")
        return name, parse_curve(rest, study)[1]
    if spec in NAMED_CURVES:
        try:
            return spec, named_curve(study, spec)
        except FileNotFoundError as exc:
            raise ValueError(f"--curve best: {exc}") from None
    coefficients = {}
    for part in spec.split(";"):
        match = _COEFFICIENT.match(part)
        if not match:
            raise ValueError(f"--curve {spec!r}: expected initial, parabola, best, a family "
                             f"({', '.join(geometry.FAMILIES)}) or 'A5=...;A4=...;A3=...' "
                             "(optionally 'NAME:A5=...')" + geometry.families.ifc_hint(spec))
        j = int(match.group(1))
        if j in coefficients:
            raise ValueError(f"--curve {spec!r}: A{j} is given twice")
        try:
            coefficients[j] = float(match.group(2))
        except ValueError:
            raise ValueError(f"--curve {spec!r}: A{j} = {match.group(2)!r} is not a number") from None
    c = study.start
    try:
        curve = geometry.TransitionCurve(c.degree, c.R, c.H, c.l0, coefficients)
    except ValueError as exc:
        raise ValueError(f"--curve {spec!r}: {exc}") from None
    if abs(curve.end_value - 1.0) > _NORMALIZATION_TOLERANCE:
        raise ValueError(f"--curve {spec!r}: not normalized: k(l0) R = {curve.end_value:.6g}, "
                         "expected 1 (sum j (j - 1) A_j = 1)")
    label = "A" + "_".join(f"{j}{a:+.6g}" for j, a in sorted(coefficients.items(), reverse=True))
    return label, curve.normalized()


def _tc_share(ts, route, settings) -> float:
    """Part of QF1 collected on the TC (the rest comes from the arc)."""
    s_a, s_b = route.qf_stretch
    qf = quality_function(ts, route, "QF1", settings)
    tc = quality_function(ts, route, "QF1", settings, stretch=(route.tc_start, route.tc_end))
    return float(tc * route.curve.l0 / (qf * (s_b - s_a))) if qf > 0 else float("nan")


def _arc_amplitude(ts, route) -> float:
    """Half peak-to-peak of the trailing wheelset's lateral offset over the half of the QF
    stretch's arc farther from the TC [mm]: the hunting the arc keeps (the column keeps the
    2-axle car's name ws2; a bogie vehicle's trailing wheelset is ws4)."""
    s_a, s_b = route.qf_stretch
    if route.reverse:
        inside = (ts["s"] >= s_a) & (ts["s"] <= 0.5 * (s_a + route.tc_start))
    else:
        inside = (ts["s"] >= 0.5 * (route.tc_end + s_b)) & (ts["s"] <= s_b)
    trailing = max((k for k in ts if k.startswith("ws") and k.endswith("_y")), default="ws2_y")
    y = ts[trailing][inside]
    return float(500.0 * (y.max() - y.min())) if y.size else float("nan")


def compare_run(study: Study, spec: str, lowpass_hz: float, progress=None,
                keep_runs=None) -> dict:
    """One row: a curve under a study's set-up, read with each measure (progress lines to
    ``progress``, default the logger tcsim.study). The run is kept in
    keep_runs/<study>/<curve>/ (and reused from there) if ``keep_runs`` is given, else only in
    memory."""
    label, curve = parse_curve(spec, study)
    folder = Path(keep_runs) / study.name / label if keep_runs is not None else None
    with Evaluator(study, progress=progress) as evaluator:
        info = evaluator.reference_run(label, curve, folder=folder)
    row = {"study": study.name, "curve": label, "l0": curve.l0, "status": info["status"],
           "wall_time": info["wall_time"]}
    if info["status"] != "ok":
        return row
    ts = evaluator.runs[label][1]
    if ts is None:  # a run reused from its folder
        ts = timeseries.read(folder / timeseries.FILENAME)
    route = study.route(curve, evaluator.s0)
    own = study.objective.settings  # the study's differentiation and filter, each measure
    for measure in MEASURES:
        settings = dataclasses.replace(own, measure=measure)
        for criterion in ("QF1", "QF2"):
            row[f"{criterion}_{measure}"] = quality_function(ts, route, criterion, settings)
    felt = dataclasses.replace(own, measure="felt")
    row["QF1_felt_lowpass"] = quality_function(
        ts, route, "QF1", dataclasses.replace(felt, filter_cutoff_hz=lowpass_hz))
    row["TC_share_QF1_felt"] = _tc_share(ts, route, felt)
    row["ws2_arc_amplitude_mm"] = _arc_amplitude(ts, route)
    return row


def compare(studies: list, specs: list, lowpass_hz: float = 10.0, out=None, progress=None,
            speeds=None, workers: int = 1, keep_runs=None) -> list:
    """Rows of :func:`compare_run` for every study and curve, or with ``speeds`` [km/h] those
    of :func:`speed_rows` (in ``workers`` processes); written to ``out`` (CSV, its units beside
    it in <name>_units.csv) if given. The runs are kept (and reused) under
    ``keep_runs``/<study>/ if given, else only in memory."""
    progress = reporter(progress)  # one counted task over every run (tcsim.study.progress)
    if speeds:
        rows = []
        for study in studies:
            with Evaluator(study, workers, progress=progress) as evaluator:
                curves = dict(parse_curve(spec, study) for spec in specs)
                # each speed run in m/s, shown as given (km/h: the table's edge)
                rows += speed_rows(evaluator, curves, {v: ms(v) for v in speeds},
                                   Path(keep_runs) / study.name if keep_runs is not None else None)
    else:
        # a study's curve is a simulation in each of its cases
        with progress.task("compare", sum(len(s.cases) or 1 for s in studies) * len(specs),
                           "simulations"):
            rows = [compare_run(study, spec, lowpass_hz, progress, keep_runs) for study in studies
                    for spec in specs]
    if out is not None:
        write_csv(rows, out, *((SPEED_COLUMNS, speed_units(studies)) if speeds
                               else (COLUMNS, UNITS)))
    return rows


def format_rows(rows: list, columns=COLUMNS) -> str:
    """The rows as a Markdown table (numbers to 4 significant digits)."""
    def cell(v):
        return "-" if v is None else f"{v:.4g}" if isinstance(v, float) else str(v)
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(r.get(c)) for c in columns) + " |" for r in rows]
    return "\n".join(lines)
