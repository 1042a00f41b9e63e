"""The massless track (track_models/flexible_massless.yaml) against the paper's discrete track
(flexible_discrete.yaml): the same runs on both, the design criteria side by side.

Bloss and the parabola (each its own length by (4.4)-(4.5)) on Routes 1 to 4 of Table 2 with
the freight car at the routes' speeds, one design optimum of docs/design.md (Route 1's P_CT
optimum), and the passenger coach on Routes 1 and 2 at 120 km/h. Per run and track: P_CT
(EN 12299, standing), the comfort-filtered QF1 (objectives.COMFORT_FILTERED), the largest
(Y/Q)_2m and |(sum Y)_2m| (EN 14363, tcsim.safety), the paper's QF1, the steps and the wall
time; then the massless track's relative differences and whether each lies within the issue's
tolerance (P_CT, filtered QF1 1 %; (Y/Q)_2m, (sum Y)_2m 3 %; QF1 2 %), and the leading
wheelset's mean creepages in the arc (20 m to 100 m past the TC) on both tracks.

    python benchmarks/track_equivalence.py [--quick] [--max-step 0.004] [--out FILE.csv]
        (the coach also on flexible_massless_spin: FAST_TRACKS)
    python benchmarks/track_equivalence.py --stability    # the linear critical speeds
    python benchmarks/track_equivalence.py --cycles [--max-step 0.004]   # the nonlinear cycles

The paper's track runs with the default settings (its step is held at 0.61 ms by its track
masses); the massless track with DOPRI5's largest step at --max-step (the design studies').

--quick: Routes 1 and 2 with the freight car only; --vehicle NAME: only that vehicle's runs.

--cycles: the freight car's nonlinear cycles of tcsim.stability (200 m after 0.2 mm and 5 mm of
the leading wheelset, on the straight and in Route 1's arc entered through its Bloss curve, at
30, 60, 90 and 120 km/h) on both tracks: the worse wheelset's amplitude, frequency and cycle.
"""

import argparse

import numpy as np
from vehicle_routes import ROUTES as DESIGN_ROUTES

from tcsim.csvfile import write_csv
from tcsim.geometry import Route, TransitionCurve, parabola, standard_curve, transition_length
from tcsim.model.parameters import builtin, load_track, load_vehicle
from tcsim.objectives import COMFORT_FILTERED, criterion_value
from tcsim.simulate import simulate
from tcsim.stability import (
    LARGE_DISTURBANCE,
    SMALL_DISTURBANCE,
    Arc,
    disturbed_run,
    hunting,
    linear_critical_speed,
    linear_scan,
)
from tcsim.units import ms

TRACKS = ("flexible_discrete", "flexible_massless")
# the fast tracks each vehicle's runs are compared on: the coach's creep saturates in two-point
# contact, where the quasi-static spin changes its creepages (docs/results.md)
FAST_TRACKS = {"freight_2axle": ("flexible_massless",),
               "passenger_coach": ("flexible_massless", "flexible_massless_spin")}
# (route, R [m], H [m], a_lim [m/s^2], speed [km/h]) of Table 2
TABLE2 = (("Route 1", 1200.0, 0.075, 0.0, 87.33), ("Route 2", 1200.0, 0.075, 0.6, 130.21),
          ("Route 3", 2000.0, 0.045, 0.0, 87.33), ("Route 4", 2000.0, 0.045, 0.3, 130.21))
COACH_SPEED = 120.0  # km/h
# criterion: (summary key or criterion, tolerance)
TOLERANCES = {"PCT_standing": 0.01, "QF1_filtered": 0.01, "YQ_max": 0.03, "sumY_max_kN": 0.03,
              "QF1": 0.02}


def cases(quick):
    """(vehicle, route name, curve name, curve, speed [km/h])."""
    out = []
    for name, R, H, a_lim, kmh in TABLE2[:2] if quick else TABLE2:
        v = ms(kmh)
        l0, l0_p = transition_length(5, H, v, a_lim), transition_length(3, H, v, a_lim)
        out.append(("freight_2axle", name, "Bloss", standard_curve(5, R, H, l0), kmh))
        out.append(("freight_2axle", name, "parabola", parabola(R, H, l0_p), kmh))
    if quick:
        return out
    route, l0, _, optima = DESIGN_ROUTES[0]
    _, a5, a4, a3 = optima["P_CT optimum"]
    out.append(("freight_2axle", route, "P_CT optimum",
                TransitionCurve(5, 1200.0, 0.075, l0, coefficients={5: a5, 4: a4, 3: a3}),
                87.33))
    for name, R, H, a_lim, kmh in TABLE2[:2]:
        v = ms(kmh)
        l0, l0_p = transition_length(5, H, v, a_lim), transition_length(3, H, v, a_lim)
        for curve_name, curve in (("Bloss", standard_curve(5, R, H, l0)),
                                  ("parabola", parabola(R, H, l0_p))):
            out.append(("passenger_coach", name, curve_name, curve, COACH_SPEED))
    return out


def measures(vehicle, curve, kmh, track, settings):
    route = Route(curve, straight_length=50.0, arc_length=100.0, run_out=15.0)
    r = simulate(route, builtin("vehicle", vehicle), builtin("track", track), ms(kmh),
                 settings=settings)
    s = r.summary
    out = dict(status=r.status, steps=s["steps"], wall=s["wall_time"])
    if r.status == "ok":
        ts = r.timeseries
        arc = (ts["s"] > route.tc_end + 20.0) & (ts["s"] < route.tc_end + 100.0)
        for name in ("xi_1R", "eta_1R", "xi_1L", "eta_1L"):     # the leading wheelset's
            out[name + "_arc"] = float(np.mean(ts[name][arc]))
        out.update(PCT_standing=criterion_value("PCT_standing", r, route),
                   QF1_filtered=criterion_value("QF1", r, route, settings=COMFORT_FILTERED),
                   YQ_max=s["YQ_max"], sumY_max_kN=s["sumY_max_kN"], QF1=s["QF1"])
    return out


def linear_critical_speeds(kmh=np.arange(10.0, 62.0, 4.0)):
    """The freight car's linear critical speed on the straight and its hunting mode's damping
    ratio at each speed [km/h] on both tracks (tcsim.stability)."""
    vehicle = load_vehicle(builtin("vehicle", "freight_2axle"))
    for name in TRACKS:
        modes = [hunting(m) for m in linear_scan(vehicle, load_track(builtin("track", name)),
                                                  ms(kmh))]
        zeta = [m.damping_ratio for m in modes]
        print(f"{name}: linear critical speed {linear_critical_speed(kmh, zeta):.2f} km/h; "
              "damping ratio (frequency) of hunting at "
              + ", ".join(f"{v:.0f} km/h {z:+.4f} ({m.frequency:.2f} Hz)"
                          for v, z, m in zip(kmh, zeta, modes)), flush=True)


CYCLE_SPEEDS = (30.0, 60.0, 90.0, 120.0)   # km/h, docs/stability.md's scan


def nonlinear_cycles(max_step):
    """The freight car's motion after the small and the large disturbance on both tracks, on
    the straight and in Route 1's arc (tcsim.stability.disturbed_run), each pair printed with
    the massless track's differences in amplitude and frequency."""
    vehicle = load_vehicle(builtin("vehicle", "freight_2axle"))
    tracks = {name: load_track(builtin("track", name)) for name in TRACKS}
    settings = {TRACKS[0]: {}, TRACKS[1]: {"max_step": max_step}}
    arc = Arc(standard_curve(5, 1200.0, 0.075, 48.73))
    for kmh in CYCLE_SPEEDS:
        for place, where in (("straight", {}), ("arc", {"arc": arc})):
            for d in (SMALL_DISTURBANCE, LARGE_DISTURBANCE):
                if where:
                    where = dict(where, through_tc=d == SMALL_DISTURBANCE)
                m = [disturbed_run(vehicle, tracks[t], ms(kmh), d, settings=settings[t],
                                   **where) for t in TRACKS]
                print(f"{kmh:5.0f} km/h {place:8s} after {1e3 * d:g} mm: amplitude "
                      f"{1e3 * m[0].amplitude:.2f} / {1e3 * m[1].amplitude:.2f} mm "
                      f"({m[1].amplitude / m[0].amplitude - 1:+.1%}), frequency "
                      f"{m[0].frequency:.3f} / {m[1].frequency:.3f} Hz "
                      f"({m[1].frequency / m[0].frequency - 1:+.1%}), cycle {m[0].cycle} / "
                      f"{m[1].cycle}, growth per 20 m {m[0].growth:.3f} / {m[1].growth:.3f}",
                      flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--stability", action="store_true",
                        help="only the linear critical speeds on both tracks")
    parser.add_argument("--cycles", action="store_true",
                        help="only the nonlinear cycles on both tracks")
    parser.add_argument("--max-step", type=float, default=0.004,
                        help="DOPRI5's largest step [s] on the massless track (the paper's track "
                        "runs with the default settings)")
    parser.add_argument("--vehicle", default=None, help="only this vehicle's runs")
    parser.add_argument("--out", default=None, help="CSV of the rows")
    args = parser.parse_args()
    if args.stability:
        linear_critical_speeds()
        return
    if args.cycles:
        nonlinear_cycles(args.max_step)
        return
    rows = []
    for vehicle, route, curve_name, curve, kmh in cases(args.quick):
        if args.vehicle not in (None, vehicle):
            continue
        ref = measures(vehicle, curve, kmh, TRACKS[0], {})
        for track in FAST_TRACKS[vehicle]:
            fast = measures(vehicle, curve, kmh, track, {"max_step": args.max_step})
            rows.append(compared(vehicle, route, curve_name, curve, kmh, track, ref, fast))
    if args.out:
        write_csv(rows, args.out, list(dict.fromkeys(k for r in rows for k in r)))


def compared(vehicle, route, curve_name, curve, kmh, track, ref, fast):
    """The row of one run on the paper's track (ref) and on a fast track, printed."""
    row = dict(vehicle=vehicle, route=route, curve=curve_name, l0=curve.l0, speed_kmh=kmh,
               track=track, status=f"{ref['status']}/{fast['status']}",
               steps=f"{ref['steps']}/{fast['steps']}",
               wall_ratio=fast["wall"] / ref["wall"])
    text = []
    for key, tol in TOLERANCES.items():
        if key not in ref or key not in fast:
            continue
        diff = fast[key] / ref[key] - 1.0
        row[key], row[key + "_massless"], row[key + "_diff"] = ref[key], fast[key], diff
        text.append(f"{key} {ref[key]:.4g} -> {fast[key]:.4g} ({diff:+.2%}"
                    f"{'' if abs(diff) <= tol else ' MISS'})")
    for key in ("xi_1R_arc", "eta_1R_arc", "xi_1L_arc", "eta_1L_arc"):
        if key in ref and key in fast:
            row[key], row[key + "_massless"] = ref[key], fast[key]
    creep = ", ".join(f"{k[:-4]} {row[k]:.3e}/{row[k + '_massless']:.3e}"
                      for k in ("xi_1R_arc", "eta_1R_arc", "xi_1L_arc", "eta_1L_arc")
                      if k in row)
    text.append(f"mean creepages in the arc (paper's/massless track) {creep}")
    print(f"{vehicle} {route} {curve_name} ({curve.l0:.2f} m, {kmh:.2f} km/h) {track} "
          f"{row['status']}, steps {row['steps']}, wall x{row['wall_ratio']:.2f}: "
          + "; ".join(text), flush=True)
    return row


if __name__ == "__main__":
    main()
