"""The band check of a multi-case study: its curves across the cases' speeds and the speeds
between them, with the study's own vehicle and track (band.csv, runs/band/, the
criterion-speed figure). tcsim.run calls it after the optimization."""

from __future__ import annotations

from tcsim.csvfile import write_csv
from tcsim.study import criteria, plots
from tcsim.units import kmh, ms


def band_speeds(cases) -> list:
    """The cases' speeds [m/s] and the midpoints between neighbours: where a robust optimum
    is checked (a midpoint is a speed of the band table: a whole micro-km/h, 87.5 between 80
    and 95)."""
    speeds = sorted({c.speed for c in cases})
    return sorted(set(speeds) | {ms(round(0.5 * (kmh(a) + kmh(b)), 6))
                                 for a, b in zip(speeds, speeds[1:])})


def band_check(evaluator, folder, best_curve) -> dict:
    """The study's initial curve, its parabola, its optimum (``best_curve``, None: none) and
    its band_curves across the band, run by ``evaluator`` into ``folder`` (a ResultFolder):
    band.csv (its units in band_units.csv); returns {name: figure}. A case with the study's
    own vehicle and track is a speed of the band: its run is reused."""
    study = evaluator.study
    curves = {"initial": study.initial, "parabola": study.parabola()}
    if best_curve is not None:
        curves["best"] = best_curve
    curves.update({name: study.family(name) for name in study.band_curves})
    known = {(label, c.speed): folder.run(label, c.name) for label in curves
             for c in study.cases
             if (c.vehicle_path, c.track_path) == (study.vehicle_path, study.track_path)}
    rows = criteria.speed_rows(evaluator, curves, {kmh(v): v for v in band_speeds(study.cases)},
                               folder.band_runs, known)
    write_csv(rows, folder.band, criteria.SPEED_COLUMNS, criteria.speed_units([study]))
    return {"criterion_speed": plots.speed_figure(rows, study.criterion,
                                                 [c.speed_kmh for c in study.cases])}
