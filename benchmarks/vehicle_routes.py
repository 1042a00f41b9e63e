"""A vehicle on Routes 1 and 2 (R = 1200 m, H = 75 mm; TC lengths 48.73 m and 72.66 m):
Bloss, the parabola (its own length, as in docs/design.md) and docs/design.md's design optima,
each at the same speeds, read by P_CT (EN 12299, standing) and the comfort-filtered QF1 (felt
lateral acceleration low-passed at 0.5 Hz, then differentiated: objectives.COMFORT_FILTERED).

    python benchmarks/vehicle_routes.py [--vehicle passenger_coach] [--speed 120 --speed 140 ...]
        [--out FILE.csv]

Prints one row per route, curve and speed, with each curve's ratio to Bloss at that speed.
"""

import argparse

from tcsim.csvfile import write_csv
from tcsim.geometry import Route, TransitionCurve, parabola, standard_curve
from tcsim.model.parameters import builtin
from tcsim.objectives import COMFORT_FILTERED, criterion_value
from tcsim.simulate import simulate
from tcsim.units import ms

R, H = 1200.0, 0.075
# (route, TC length [m], the parabola's own length [m], {optimum name: (study, A5, A4, A3)})
ROUTES = (
    ("Route 1", 48.73, 32.49, {
        "P_CT optimum": ("route01_pct", 0.02857980723989439, -0.07150743283970289,
                         0.2144155082130911),
        "filtered-QF1 optimum": ("route01_qf1_filtered", 0.015182730042741817,
                                 -0.06687426528133804, 0.24980609708687)}),
    ("Route 2", 72.66, 48.44, {
        "mixed optimum (2 cases)": ("route01_mixed", -0.01798050981400929,
                                    0.0448097119983796, 0.13698227538327176),
        "mixed optimum (4 cases)": ("route01_mixed_band", -0.07299120397537691,
                                    0.18247805595767255, 0.045014568002577894)}),
)


def curves(l0, l0_parabola, optima):
    out = {"Bloss": standard_curve(degree=5, R=R, H=H, l0=l0),
           "parabola": parabola(R, H, l0_parabola)}
    for name, (_, a5, a4, a3) in optima.items():
        out[name] = TransitionCurve(5, R, H, l0, coefficients={5: a5, 4: a4, 3: a3})
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--vehicle", default="passenger_coach")
    parser.add_argument("--track", default="flexible_discrete")
    parser.add_argument("--speed", type=float, action="append", help="km/h (repeatable)")
    parser.add_argument("--out", default=None, help="CSV of the rows")
    args = parser.parse_args()
    speeds = args.speed or [120.0, 140.0, 160.0]
    vehicle, track = builtin("vehicle", args.vehicle), builtin("track", args.track)
    rows = []
    for route_name, l0, l0_parabola, optima in ROUTES:
        bloss = {}
        for curve_name, curve in curves(l0, l0_parabola, optima).items():
            route = Route(curve, straight_length=50.0, arc_length=100.0, run_out=15.0)
            for kmh in speeds:
                r = simulate(route, vehicle, track, ms(kmh))
                pct = criterion_value("PCT_standing", r, route)
                qf1 = criterion_value("QF1", r, route, settings=COMFORT_FILTERED)
                bloss.setdefault(kmh, (pct, qf1))
                row = dict(route=route_name, curve=curve_name, l0=curve.l0, speed_kmh=kmh,
                           status=r.status, PCT_standing=pct, QF1_filtered=qf1,
                           PCT_vs_Bloss=pct / bloss[kmh][0], QF1_vs_Bloss=qf1 / bloss[kmh][1])
                rows.append(row)
                print(f"{route_name} {curve_name:24s} {curve.l0:6.2f} m {kmh:5.1f} km/h "
                      f"{r.status}: P_CT {pct:.4f} % ({row['PCT_vs_Bloss']:.3f} of Bloss), "
                      f"filtered QF1 {qf1:.4f} m/s^3 ({row['QF1_vs_Bloss']:.3f})", flush=True)
    if args.out:
        write_csv(rows, args.out, list(rows[0]))


if __name__ == "__main__":
    main()
