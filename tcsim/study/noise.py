"""How noisy a study's criterion is near a curve, beside its slope: what an optimizer can resolve.

The criterion of a simulated run is a smooth function of the curve's coefficients plus a part
that is not: the car body's hunting phase, the step-size control of the integrator. A line
search with steps where the smooth change is smaller than that part follows noise. Here the
criterion (the study's own, over its cases with its aggregate) is evaluated at 2 n + 1 points
x + t d, t = -n h .. n h, along a unit direction d of the free parameters (the study's first
Powell direction, towards the parabola, or one coefficient), and a parabola in t is fitted by
least squares. The residuals' standard deviation is the noise; with the fitted slope at t = 0
it gives the smallest step whose smooth change equals the noise, h_min = noise / |slope|.

    tcsim noise STUDY [--curve initial] [--direction parabola|A5|A4|...] [--step H] [--points N]

writes noise.json (with a ``units`` table) and noise.csv (with each case's own value; its units
in noise_units.csv) into <output>/noise/ and prints the figures. Powell's xtol (in parameter
units) below h_min, or its ftol below the relative noise, asks for more than the criterion
holds.
"""

from __future__ import annotations

import json

import numpy as np

from tcsim import geometry
from tcsim.atomic import write_atomic
from tcsim.csvfile import write_csv
from tcsim.objectives import CRITERION_UNITS
from tcsim.study.compare import parse_curve
from tcsim.study.evaluator import Evaluator
from tcsim.study.folder import ResultFolder

COLUMNS = ("t", "QF", "fit", "residual", "status", "reason")  # then each case's value


def direction(study, x: np.ndarray, which: str) -> np.ndarray:
    """A unit direction in the free parameters x of a study's curve: towards the parabola, or
    along A_j; raises ValueError for another name."""
    n = x.size
    if which == "parabola":
        c = study.start
        target = geometry.free_parameters(
            geometry.TransitionCurve(c.degree, c.R, c.H, c.l0, {3: 1.0 / 6.0}), study.idz)
        d = target - x
        if np.linalg.norm(d) == 0:
            raise ValueError("the curve is the parabola: give --direction A<j>")
        return d / np.linalg.norm(d)
    names = [f"A{study.start.degree - k}" for k in range(n)]
    if which not in names:
        raise ValueError(f"--direction must be parabola or one of the free coefficients "
                         f"{', '.join(names)}, got {which!r}")
    return np.eye(n)[names.index(which)]


def fit(t, values) -> dict:
    """Least-squares parabola through (t, values): slope at 0, noise (residual standard
    deviation, 3 fitted parameters), relative noise and h_min = noise / |slope|."""
    t, q = np.asarray(t, dtype=float), np.asarray(values, dtype=float)
    scale = float(np.max(np.abs(t))) or 1.0  # fitted in t / scale: any step is well posed
    c2, c1, c0 = np.polyfit(t / scale, q, 2) / np.array([scale**2, scale, 1.0])
    residual = q - np.polyval([c2, c1, c0], t)
    noise = float(np.sqrt(np.sum(residual**2) / max(t.size - 3, 1)))
    return {"value": float(c0), "slope": float(c1), "curvature": float(2 * c2),
            "noise": noise, "noise_relative": noise / abs(c0) if c0 else float("nan"),
            "resolvable_step": noise / abs(c1) if c1 else float("inf"),
            "residuals": residual.tolist()}


def estimate(study, curve_spec="initial", which="parabola", step=1e-3, points=4, workers=1,
             progress=None) -> dict:
    """The noise estimate of ``study``'s criterion near a curve (see the module); written to
    <output>/noise/."""
    label, curve = parse_curve(curve_spec, study)
    with Evaluator(study, workers, progress=progress) as evaluator:
        x = geometry.free_parameters(curve, study.idz)
        d = direction(study, x, which)
        ts = step * np.arange(-points, points + 1)
        evaluator.relative_reference()
        rows = []
        with evaluator.progress.task(f"[{study.name}] noise", ts.size, "evaluations"):
            for t in ts:
                rec = evaluator.evaluate(study.curve(x + t * d))
                rows.append({"t": float(t), "QF": rec["QF"], "status": rec["status"],
                             "reason": rec["reason"], **(rec.get("cases") or {})})
                evaluator.progress.step(f"[{study.name}] noise: t = {t:+.3g}: {rec['status']} "
                                        f"{study.criterion} = {rec['QF']}")
    ok = [r for r in rows if r["status"] == "ok"]
    if len(ok) >= 4:
        result = fit([r["t"] for r in ok], [r["QF"] for r in ok])
        for r, res in zip(ok, result.pop("residuals")):
            r["residual"] = res
            r["fit"] = r["QF"] - res
    else:  # a result all the same: which runs failed and why is in noise.csv
        result = {"value": None, "slope": None, "noise": None, "noise_relative": None,
                  "resolvable_step": None,
                  "message": f"only {len(ok)} of {len(rows)} runs succeeded: no estimate"}
    result.update(study=study.name, criterion=study.criterion, curve=label,
                  direction=which, unit_direction=d.tolist(), step=step, points=len(rows),
                  ok=len(ok), cases=[c.to_dict() for c in study.cases])
    # the criterion's unit (a relative objective's aggregate: a ratio); t and the steps:
    # coefficient units (-); each case's column: its own criterion's
    unit = "-" if study.objective.relative else CRITERION_UNITS.get(study.criterion, "?")
    result["units"] = {k: unit if k in ("value", "slope", "curvature", "noise") else "-"
                       for k in ("value", "slope", "curvature", "noise", "noise_relative",
                                 "resolvable_step", "step")}
    folder = ResultFolder(study.output)
    folder.noise.mkdir(parents=True, exist_ok=True)
    write_atomic(folder.noise_json, json.dumps(result, indent=1) + "\n")
    cases = {c.name: study.criterion_for(c) for c in study.cases}
    write_csv(rows, folder.noise_csv, COLUMNS + tuple(cases),
              {c: unit for c in COLUMNS} | {"t": "-", "status": "", "reason": ""}
              | {name: CRITERION_UNITS.get(c.name, "?") if c is not None else ""
                 for name, c in cases.items()})
    result["folder"] = str(folder.noise)
    return result
