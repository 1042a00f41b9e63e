"""The stability analysis of a vehicle and track over speeds: the table of the linear and the
nonlinear results (stability.csv, stability.json), the figures (bifurcation.png, root_locus.png)
and the critical speeds' wording. ``tcsim stability`` runs it (bad input is an error message
and exit code 2, before anything is written); every file is written atomically
(:mod:`tcsim.atomic`)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tcsim.atomic import atomic_path, write_atomic
from tcsim.csvfile import write_csv
from tcsim.stability.figures import bifurcation_figure, root_locus_figure
from tcsim.stability.linear import hunting, linear_critical_speed, linear_scan
from tcsim.stability.nonlinear import (
    CYCLES,
    LARGE_DISTURBANCE,
    RUN_LENGTH,
    SMALL_DISTURBANCE,
    disturbed_run,
    nonlinear_critical_speed,
)
from tcsim.units import ms

LINEAR_FROM_KMH = 10.0
LINEAR_STEP_KMH = 2.5
COLUMNS = ("speed_kmh", "amplitude_mm", "frequency_hz", "damping_ratio", "cycle", "track",
           "amplitude_small_mm", "amplitude_large_mm", "cycle_small", "cycle_large",
           "offset_ws1_mm", "offset_ws2_mm")
UNITS = dict({c: "mm" for c in COLUMNS if c.endswith("_mm")}, speed_kmh="km/h",
             frequency_hz="Hz", damping_ratio="-", cycle="", track="", cycle_small="",
             cycle_large="")  # stability_units.csv


def _motion_row(row, pair):
    """Fill a row's nonlinear columns from the motions after the small and the large
    disturbance."""
    worse = max(pair, key=lambda m: (CYCLES.index(m.cycle), m.amplitude))
    row.update(amplitude_mm=1e3 * max(m.amplitude for m in pair), cycle=worse.cycle,
               amplitude_small_mm=1e3 * pair[0].amplitude,
               amplitude_large_mm=1e3 * pair[1].amplitude,
               cycle_small=pair[0].cycle, cycle_large=pair[1].cycle,
               offset_ws1_mm=1e3 * pair[0].offsets[0], offset_ws2_mm=1e3 * pair[0].offsets[1])
    return row


def stability_table(vehicle, track, speeds_kmh, nonlinear=True, length=RUN_LENGTH,
                    small=SMALL_DISTURBANCE, large=LARGE_DISTURBANCE,
                    linear_step_kmh=LINEAR_STEP_KMH, arc=None, progress=None):
    """Rows (dicts of COLUMNS) at each speed [km/h], the linear speeds [km/h] with their modes,
    and the critical speeds {"linear_kmh", "nonlinear_kmh", "nonlinear_arc_kmh"} [km/h].

    The linear analysis runs at the given speeds and on a grid of linear_step_kmh from
    LINEAR_FROM_KMH to the highest speed (it is cheap; the linear critical speed and the root
    locus come from all of them). frequency_hz, damping_ratio: the linear hunting mode on the
    straight (empty in the arc's rows); amplitude_mm and cycle: the larger amplitude of the
    worse wheelset at the end of the runs after the small and the large disturbance [m] (each
    also in its own column) and the worse cycle; offset_ws1_mm, offset_ws2_mm: the wheelsets'
    mean lateral coordinates over the last window after the small disturbance; track:
    "straight", or "arc" for the runs in the :class:`Arc` `arc` (one more row per speed; the
    small disturbance enters through its transition curve, the large one starts in it). The
    nonlinear columns are empty without the nonlinear runs. ``progress`` (True, False, None
    or a function of a line: tcsim.study.progress.reporter) gets a line after each nonlinear
    run, True a bar on a terminal.
    """
    speeds = sorted(float(v) for v in speeds_kmh)
    from tcsim.study.progress import reporter  # a bar on a terminal, else lines
    task = reporter(progress).task("stability", (2 + 2 * (arc is not None)) * len(speeds)
                                   * nonlinear, "nonlinear runs")

    def disturbed(v, d, **where):
        try:
            motion = disturbed_run(vehicle, track, ms(v), d, length, **where)
        except BaseException:  # Ctrl-C too: the bar goes
            task.close()
            raise
        task.step(f"stability: {v:g} km/h, {1e3 * d:g} mm disturbance"
                  + (" in the arc" if where else " on the straight"))
        return motion

    grid = np.arange(LINEAR_FROM_KMH, speeds[-1] + 1e-9, linear_step_kmh)
    linear_speeds = sorted(set(speeds) | {round(float(v), 9) for v in grid})
    modes = dict(zip(linear_speeds,
                     linear_scan(vehicle, track, [ms(v) for v in linear_speeds])))
    rows, motions = [], {"straight": [], "arc": []}
    for v in speeds:
        h = hunting(modes[v])
        row = dict.fromkeys(COLUMNS, "")
        row.update(speed_kmh=v, frequency_hz=h.frequency, damping_ratio=h.damping_ratio,
                   track="straight")
        rows.append(row)
        if not nonlinear:
            continue
        pair = [disturbed(v, d) for d in (small, large)]
        motions["straight"].append(pair)
        _motion_row(row, pair)
        if arc is not None:
            pair = [disturbed(v, d, arc=arc, through_tc=tc)
                    for d, tc in ((small, True), (large, False))]
            motions["arc"].append(pair)
            rows.append(_motion_row(dict(dict.fromkeys(COLUMNS, ""), speed_kmh=v, track="arc"),
                                    pair))
    critical = dict(
        linear_kmh=linear_critical_speed(
            linear_speeds, [hunting(modes[v]).damping_ratio for v in linear_speeds]),
        nonlinear_kmh=nonlinear_critical_speed(speeds, motions["straight"]) if nonlinear
        else None,
        nonlinear_arc_kmh=nonlinear_critical_speed(speeds, motions["arc"])
        if nonlinear and arc is not None else None)
    return rows, modes, critical


def write_results(out, vehicle, track, speeds_kmh, nonlinear=True, length=RUN_LENGTH,
                  small=SMALL_DISTURBANCE, large=LARGE_DISTURBANCE,
                  linear_step_kmh=LINEAR_STEP_KMH, arc=None, progress=True):
    """The analysis of :func:`stability_table` (same arguments; disturbances [m]) into the
    folder `out` (created): stability.csv (its units in stability_units.csv), stability.json
    (critical speeds and set-up),
    bifurcation.png and root_locus.png, each written atomically; prints the table's rows."""
    speeds = sorted(speeds_kmh)
    rows, modes, critical = stability_table(vehicle, track, speeds, nonlinear, length, small,
                                            large, linear_step_kmh, arc, progress)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, out / "stability.csv", COLUMNS, UNITS, digits=6)
    arc_info = None if arc is None else dict(R_m=arc.curve.R, cant_mm=1e3 * arc.curve.H,
                                             tc_degree=getattr(arc.curve, "degree", None),
                                             tc_family=getattr(arc.curve, "family", None),
                                             tc_length_m=arc.curve.l0,
                                             cant_pivot=arc.cant_pivot)
    modes_hunting = [hunting(m) for m in modes.values()]
    write_atomic(out / "stability.json", json.dumps(dict(
        critical, vehicle=vehicle.name, track=track.name, speeds_kmh=speeds, arc=arc_info,
        small_disturbance_mm=1e3 * small, large_disturbance_mm=1e3 * large,
        run_length_m=length, linear_speeds_kmh=list(modes),
        linear_damping_ratio=[h.damping_ratio for h in modes_hunting],
        linear_frequency_hz=[h.frequency for h in modes_hunting]), indent=2))
    for name, fig in (("bifurcation.png", bifurcation_figure(rows, critical, arc)),
                      ("root_locus.png", root_locus_figure(modes))):
        with atomic_path(out / name) as tmp:
            fig.savefig(tmp, dpi=120)
    for row in rows:
        print(", ".join(f"{c} {row[c]:.4g}" if isinstance(row[c], float) else f"{c} {row[c]}"
                        for c in COLUMNS[:6]))
    print(critical_speed_text("linear", critical["linear_kmh"], list(modes)))
    if nonlinear:
        print(critical_speed_text("nonlinear", critical["nonlinear_kmh"], speeds))
        if arc is not None:
            print(critical_speed_text("nonlinear in the arc", critical["nonlinear_arc_kmh"],
                                      speeds))
    return rows, critical


def critical_speed_text(kind: str, critical_kmh, speeds_kmh) -> str:
    """What a critical speed found among the speeds run [km/h] says: a bound where the first or
    no speed run was unstable, the bracket of the speeds run around it otherwise (the linear
    one is interpolated: 0.1 km/h)."""
    speeds = sorted(float(v) for v in speeds_kmh)
    lowest, highest = speeds[0], speeds[-1]
    if critical_kmh is None:
        return (f"{kind} critical speed: above {highest:g} km/h (stable at every speed run, "
                f"{lowest:g} to {highest:g} km/h)" if len(speeds) > 1 else
                f"{kind} critical speed: above {highest:g} km/h (stable at the only speed run)")
    if critical_kmh <= lowest:
        return (f"{kind} critical speed: at or below {lowest:g} km/h (unstable at every speed "
                f"run, {lowest:g} to {highest:g} km/h)" if len(speeds) > 1 else
                f"{kind} critical speed: at or below {lowest:g} km/h (unstable at the only "
                "speed run)")
    if kind == "linear":
        return f"{kind} critical speed: {critical_kmh:.1f} km/h"
    below = max(v for v in speeds if v < critical_kmh)
    return (f"{kind} critical speed: between {below:g} and {critical_kmh:g} km/h (the lowest "
            f"speed run with a sustained cycle)")

