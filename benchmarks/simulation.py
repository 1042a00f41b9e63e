"""Speed of one run: Route 1 of Table 2 (Bloss curve, R = 1200 m, H = 75 mm, 87.33 km/h,
l0 = 48.73 m; 50 m straight + TC + 100 m arc) with the real contact model.

Prints, as the median of several runs: wall time, simulated time, wall time per simulated
second, contact evaluations (and per simulated second), and where the time goes: per contact
evaluation of the whole vehicle the gap search, the creep forces (with Hertz) and the rest of
the composition, each replayed in compiled loops on the wheel states of the run; per step
Exudyn (its integrator and its calls into Python) and the post-step monitor; the set-up and the
time series outside the solver. Then QF1/QF2 with the solver's step count. Each track in turn
(the paper's and the massless one by default), then per track the tangent's eigenvalues that
hold DOPRI5's step and its limit, and the wall time per simulated second against the first
track's and as a multiple of the Exudyn floor (benchmarks/exudyn_floor.py: the same bodies and
track coordinates with spring-dampers and no user function, fixed-step DOPRI5 at 0.6 ms).

    python benchmarks/simulation.py [--runs 3] [--track flexible_discrete flexible_massless]
        [--tol 1e-5] [--max-step 0.004]
    python benchmarks/simulation.py --convergence    # QF1, QF2 with tolerance / sampling halved
    python benchmarks/simulation.py --vehicle passenger_coach [--runs 3]
        [--track flexible_discrete flexible_massless flexible_massless_spin]

With --vehicle, that vehicle and the freight car run Route 1 in turns in the same process, at
the same speed (and the vehicle once more at 140 km/h): wall time per simulated second of each,
their ratio (median of the runs' ratios, each run's pair back to back), contact evaluations per
simulated second and the cost of one evaluation, and each one's multiple of its floor; for each
track given, every track's pair in each run, and each vehicle's cost against its cost on the
first track (the massless tracks at max_step 4 ms, TRACK_SETTINGS).

Stability (where a disturbance grows, the critical speeds): tcsim stability STUDY, or
python -m tcsim.stability.
"""

import argparse
import statistics
import time

import numpy as np

from exudyn_floor import FLOOR_STEP, floor_seconds
from tcsim import simulate as simulation
from tcsim.contact import gap
from tcsim.contact.creep import creep_forces
from tcsim.contact.hertz import hertz_fast_from_penetration
from tcsim.geometry import Route, standard_curve
from tcsim.jit import njit
from tcsim.model import wheel_rail as wr
from tcsim.model.assembly import contact_tables, track_coordinates
from tcsim.model.parameters import builtin, load_track, load_vehicle
from tcsim.stability import Linearization, dopri5_step_limit
from tcsim.simulate import SimulationSettings, simulate
from tcsim.units import ms


DEFAULTS = SimulationSettings()
# the massless tracks' DOPRI5 setting in the --vehicle runs (the design studies'); the paper's
# track runs at the defaults (its step is held at 0.61 ms by its track masses)
TRACK_SETTINGS = {"flexible_massless": {"max_step": 0.004},
                  "flexible_massless_spin": {"max_step": 0.004}}


def route_1():
    return Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73), straight_length=50.0,
                 arc_length=100.0, run_out=10.0)


@njit
def _gap_loop(states, u0, hu, wtab, hs, rtab, place, segments, wheel_bounds, out):
    """The contact kernel on recorded wheel states (dy, dz, theta, psi) as the model calls it."""
    total = 0
    for i in range(states.shape[0]):
        total += gap.wheel_contacts(states[i, 0], states[i, 1], states[i, 2], u0, hu, wtab, hs,
                                    rtab, place, segments, wheel_bounds, 0.0, out, states[i, 3])
    return total


@njit
def _gap_rows(states, u0, hu, wtab, hs, rtab, place, segments, wheel_bounds, rows):
    """The kernel's output rows of every recorded wheel state, (states, MAX_CONTACTS,
    N_FIELDS), unused rows zero."""
    rows[:] = 0.0
    for i in range(states.shape[0]):
        gap.wheel_contacts(states[i, 0], states[i, 1], states[i, 2], u0, hu, wtab, hs, rtab,
                           place, segments, wheel_bounds, 0.0, rows[i], states[i, 3])


@njit
def _creep_loop(contacts, mu, G, nu):
    """Hertz (from the semi-axes' curvatures) and creep forces on recorded contacts
    (a, b, xi, eta, spin, N)."""
    total = 0.0
    for i in range(contacts.shape[0]):
        a, b, xi, eta, spin, N = contacts[i]
        total += creep_forces(a, b, xi, eta, spin, N, mu, G, nu)[1]
        total += hertz_fast_from_penetration(1e-5, 1.0 / a, 1.0 / b, G, nu)[2]
    return total


@njit
def _evaluate_loop(t, q, qt, par, elements, ds, pos, dpos, rot, tables, s_guess, force, diag):
    """The whole-vehicle evaluation on recorded states, as the user function calls it."""
    for i in range(t.shape[0]):
        wr.evaluate(t[i], q[i], qt[i], par, elements, ds, pos, dpos, rot, tables, s_guess,
                    force, diag)


def _per_call_us(run, count, repeats=5):
    run()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(times) / count


class _Recorder(simulation._Monitor):
    """The run's monitor, keeping a handle on itself for the replay."""
    last = None

    def __init__(self, system, *args):
        super().__init__(system, *args)
        _Recorder.last = self

    def evaluate_us(self):
        """us per compiled evaluation of the whole vehicle on the run's accepted states."""
        s = self.system
        t, q, v = np.asarray(self.t), np.asarray(self.q), np.asarray(self.v)
        tab = s.table
        guess = s.s_guess.copy()
        force, diag = s.force.copy(), s.diag.copy()
        return _per_call_us(lambda: _evaluate_loop(
            t, q, v, s.parameters, s.elements, tab.ds, tab.position, tab.d_position,
            tab.rotation, s.contact_args, guess, force, diag), len(t))


def kernel_breakdown(vehicle):
    """us per contact evaluation of the whole vehicle in the gap search and in Hertz + creep,
    replayed on the wheel states of the last run."""
    diag = np.asarray(_Recorder.last.diag)[:, :4, :].reshape(-1, wr.N_DIAG)
    states = np.ascontiguousarray(diag[:, [wr.D_DY, wr.D_DZ, wr.D_THETA, wr.D_PSI]])
    loaded = diag[diag[:, wr.D_N] > 0]
    contacts = np.ascontiguousarray(loaded[:, [wr.D_A, wr.D_B, wr.D_XI, wr.D_ETA, wr.D_SPIN,
                                               wr.D_N]])
    per_wheel = diag[:, wr.D_CONTACTS].mean()          # contacts per wheel, each one creep call
    out = np.empty((gap.MAX_CONTACTS, gap.N_FIELDS))
    tables = contact_tables(vehicle)
    args = tables.args()
    t_gap = _per_call_us(lambda: _gap_loop(states, *args, out), len(states))
    t_creep = _per_call_us(lambda: _creep_loop(contacts, vehicle.friction, vehicle.shear_modulus,
                                               vehicle.poisson_ratio), len(contacts))
    # the windowed scan against the scan over every rail node, on the same states
    full = gap.ContactTables(tables.wheel, tables.rail, tables.setup, segment_nodes=None).args()
    t_full = _per_call_us(lambda: _gap_loop(states, *full, out), len(states))
    windowed, every = (np.empty((len(states), gap.MAX_CONTACTS, gap.N_FIELDS)) for _ in "ab")
    _gap_rows(states, *args, windowed)
    _gap_rows(states, *full, every)
    differing = int(np.sum(np.any(windowed != every, axis=(1, 2))))
    return (4 * t_gap, 4 * per_wheel * t_creep, 4 * t_full, differing, len(states),
            _Recorder.last.evaluate_us())


def floor(system):
    """Wall time per simulated second of the Exudyn floor of the system's size (median of 3)."""
    return statistics.median(floor_seconds(system.track_base // 6, system.n - system.track_base)
                             for _ in range(3))


def step_limit(track_name, speed=ms(87.33), shown=3):
    """The tangent's (tcsim.stability.Linearization, on the straight) eigenvalues that hold
    DOPRI5's step, and that limit."""
    lin = Linearization(load_vehicle(builtin("vehicle", "freight_2axle")),
                        load_track(builtin("track", track_name)), speed)
    limits = sorted((dopri5_step_limit([lam]), lam) for lam in np.linalg.eigvals(lin.matrix)
                    if lam.real < 0 and lam.imag >= 0)
    values = ", ".join(f"{lam.real:.0f}{lam.imag:+.0f}j ({1e3 * h:.2f} ms)"
                       for h, lam in limits[:shown])
    return f"DOPRI5 stable up to {1e3 * limits[0][0]:.2f} ms; eigenvalues [1/s] {values}"


def speed_runs(args):
    """The speed block of each track in turn; their costs against the first one's and against
    the Exudyn floor, measured in this process."""
    costs = {}
    for track in args.track:
        costs[track] = track_speed(args, track)
    first = args.track[0]
    print(f"\nRoute 1, wall time per simulated second (medians of {args.runs} runs), against "
          f"the Exudyn floor (same bodies and track coordinates, spring-dampers, no user "
          f"function, fixed-step DOPRI5 at {1e3 * FLOOR_STEP:.1f} ms):")
    for track in args.track:
        print(f"  {track:20s} " + step_limit(track))
    for track, (cost, base) in costs.items():
        print(f"  {track:20s} {cost:.3f} s = {cost / base:.1f} x its floor ({base:.4f} s); "
              f"{cost / costs[first][0]:.3f} x {first}")


def track_speed(args, track_name):
    route = route_1()
    settings = dict(absolute_tolerance=args.tol, relative_tolerance=args.tol,
                    max_step=args.max_step)
    vehicle = load_vehicle(builtin("vehicle", "freight_2axle"))
    track = builtin("track", track_name)
    simulation._Monitor, monitor = _Recorder, simulation._Monitor
    simulate(route, vehicle, track, ms(87.33),
             settings=dict(settings, end_s=route.tc_start))   # warm-up: compile, tables
    rows = []
    for k in range(args.runs):
        start = time.perf_counter()
        r = simulate(route, vehicle, track, ms(87.33), settings=settings)
        wall = time.perf_counter() - start
        s = r.summary
        t_gap, t_creep, t_full, differing, n_states, t_eval = kernel_breakdown(vehicle)
        rows.append(dict(wall=wall, sim=s["simulated_time"], evals=s["contact_evaluations"],
                         contact=s["contact_time"], solve=s["solve_wall_time"],
                         repeated=s["contact_repeated"], monitor=s["monitor_time"],
                         steps=s["steps"], gap=t_gap, creep=t_creep,
                         full=t_full, replay=t_eval, QF1=s["QF1"], QF2=s["QF2"],
                         status=r.status))
        print(f"run {k + 1}: {r.status} wall {wall:.2f} s (summary {s['wall_time']:.2f} s) for "
              f"{s['simulated_time']:.2f} s simulated, {s['steps']} steps, "
              f"{s['contact_evaluations']} contact evaluations, QF1 {s['QF1']}, QF2 {s['QF2']}")
    simulation._Monitor = monitor
    med = {key: statistics.median(r[key] for r in rows) for key in
           ("wall", "sim", "evals", "repeated", "contact", "solve", "monitor", "steps", "gap",
            "creep", "full", "replay")}
    per_eval = 1e6 * med["contact"] / med["evals"]
    exudyn = med["solve"] - med["contact"] - med["monitor"]
    base = floor(_Recorder.last.system)
    print(f"\nRoute 1, {track_name} track, tolerance {args.tol:g}, median of {args.runs} runs:")
    print(f"  wall time                      {med['wall']:.2f} s")
    print(f"  simulated time                 {med['sim']:.2f} s")
    print(f"  wall time per simulated second {med['wall'] / med['sim']:.3f}")
    print(f"  solver wall per simulated s    {med['solve'] / med['sim']:.3f}")
    print(f"  contact evaluations            {med['evals']:.0f} "
          f"({med['evals'] / med['sim']:.0f} per simulated second, {per_eval:.1f} us each)")
    print(f"    gap search                   {med['gap']:.1f} us (over every rail node: "
          f"{med['full']:.1f} us; outputs differ in {differing} of {n_states} wheel states)")
    print(f"    Hertz + creep forces         {med['creep']:.1f} us")
    print(f"    composition                  {med['replay'] - med['gap'] - med['creep']:.1f} us "
          f"(the whole evaluation replayed in a compiled loop: {med['replay']:.1f} us)")
    print(f"    call from Python, cold caches {per_eval - med['replay']:.1f} us")
    print(f"  steps                          {med['steps']:.0f} "
          f"({med['evals'] / med['steps']:.2f} evaluations each; "
          f"{med['repeated'] / med['steps']:.2f} more calls answered from an earlier one)")
    print(f"    Exudyn per step              {1e6 * exudyn / med['steps']:.1f} us "
          f"(integrator and its calls into Python)")
    print(f"    monitor per step             {1e6 * med['monitor'] / med['steps']:.1f} us")
    print(f"  shares of the wall time: contact {med['contact'] / med['wall']:.0%}, Exudyn "
          f"{exudyn / med['wall']:.0%}, monitor {med['monitor'] / med['wall']:.0%}, set-up and "
          f"time series {(med['wall'] - med['solve']) / med['wall']:.0%}")
    print(f"  QF1, QF2                       {rows[0]['QF1']}, {rows[0]['QF2']} m/s^3")
    # the exact path: the primary suspension from Exudyn's own connectors
    start = time.perf_counter()
    exact = simulate(route, vehicle, track, ms(87.33),
                     settings=dict(settings, compiled_suspension=False)).summary
    if exact["QF1"] is None or rows[0]["QF1"] is None:
        print(f"  with Exudyn's suspension connectors (the exact path): {exact['status']}, "
              f"{exact['reason']}")
        return med["wall"] / med["sim"], base
    print(f"  with Exudyn's suspension connectors (the exact path): wall "
          f"{time.perf_counter() - start:.2f} s, QF1 {exact['QF1']} "
          f"({exact['QF1'] / rows[0]['QF1'] - 1:+.3%}), QF2 {exact['QF2']} "
          f"({exact['QF2'] / rows[0]['QF2'] - 1:+.2%})")
    return med["wall"] / med["sim"], base


def vehicle_ratio(args):
    """The vehicle's wall time per simulated second against the freight car's on each track,
    and on each track against the first track's, measured in turns in this process (each run:
    every track's pair back to back; a shared machine: ratios, medians of the runs)."""
    route = Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73), straight_length=50.0,
                  arc_length=100.0, run_out=15.0)      # room for the coach's 10.8 m overhang
    settings = dict(absolute_tolerance=args.tol, relative_tolerance=args.tol)
    names = ("freight_2axle", args.vehicle)
    for track in args.track:                            # warm-up: compile, tables
        for name in names:
            simulate(route, builtin("vehicle", name), builtin("track", track), ms(87.33),
                     settings=dict(settings, end_s=route.tc_start))

    def cost(name, track, speed_kmh):
        r = simulate(route, builtin("vehicle", name), builtin("track", track), ms(speed_kmh),
                     settings=dict(settings, **TRACK_SETTINGS.get(track, {})))
        s = r.summary
        print(f"  {track:22s} {name:16s} {speed_kmh:6.2f} km/h: {r.status}, wall "
              f"{s['wall_time']:.2f} s for {s['simulated_time']:.2f} s simulated, {s['steps']} "
              f"steps, {s['contact_evaluations']} contact evaluations "
              f"({1e6 * s['contact_time'] / s['contact_evaluations']:.1f} us each), QF1 {s['QF1']}",
              flush=True)
        return s["wall_time"] / s["simulated_time"], s
    rows = {track: [] for track in args.track}
    for k in range(args.runs):
        print(f"run {k + 1}:")
        for track in args.track:
            (f, fs), (c, cs) = cost(names[0], track, 87.33), cost(names[1], track, 87.33)
            rows[track].append(dict(
                freight=f, vehicle=c, ratio=c / f,
                eval_ratio=(cs["contact_time"] / cs["contact_evaluations"])
                / (fs["contact_time"] / fs["contact_evaluations"]),
                evals_ratio=(cs["contact_evaluations"] / cs["simulated_time"])
                / (fs["contact_evaluations"] / fs["simulated_time"])))
    first = args.track[0]
    for track in args.track:
        fast, _ = cost(names[1], track, 140.0)
        med = {key: statistics.median(r[key] for r in rows[track]) for key in rows[track][0]}
        print(f"\nRoute 1 (87.33 km/h), {track} track, median of {args.runs} runs in turns:")
        print(f"  wall time per simulated second  freight_2axle {med['freight']:.3f}, "
              f"{args.vehicle} {med['vehicle']:.3f} ({args.vehicle} at 140 km/h: {fast:.3f})")
        ratios = ", ".join(f"{r['ratio']:.2f}" for r in rows[track])
        print(f"  ratio {args.vehicle} / freight_2axle  {med['ratio']:.2f} (median of the runs' "
              f"ratios {ratios})")
        print(f"  cost of one contact evaluation  x{med['eval_ratio']:.2f}; contact evaluations "
              f"per simulated second x{med['evals_ratio']:.2f}")
        for name, key in zip(names, ("freight", "vehicle")):
            against = [r[key] / r0[key] for r, r0 in zip(rows[track], rows[first])]
            print(f"  {name:16s} against {first}: {statistics.median(against):.3f} (median of "
                  f"the runs' ratios {', '.join(f'{x:.3f}' for x in against)})")
        coordinates = track_coordinates(load_track(builtin("track", track)))
        for name, cost_s in zip(names, (med["freight"], med["vehicle"])):
            veh = load_vehicle(builtin("vehicle", name))
            bodies = 1 + veh.wheelsets + (0 if veh.bogie is None else 2)
            base = statistics.median(floor_seconds(bodies, coordinates * veh.wheelsets)
                                     for _ in range(3))
            print(f"  {name:16s} {cost_s / base:.1f} x its Exudyn floor ({bodies} bodies, "
                  f"{coordinates * veh.wheelsets} track coordinates: {base:.4f} s)")


def convergence(args):
    route = route_1()
    base = dict(absolute_tolerance=args.tol, relative_tolerance=args.tol)
    cases = [("reference", base),
             ("tolerance / 2", dict(base, absolute_tolerance=args.tol / 2,
                                    relative_tolerance=args.tol / 2)),
             ("tolerance / 10", dict(base, absolute_tolerance=args.tol / 10,
                                     relative_tolerance=args.tol / 10)),
             ("max step / 2", dict(base, max_step=0.5 * DEFAULTS.max_step)),
             ("sampling / 2", dict(base, sampling_period=0.5 * DEFAULTS.sampling_period))]
    ref = None
    for label, settings in cases:
        r = simulate(route, builtin("vehicle", "freight_2axle"), builtin("track", args.track[0]),
                     ms(87.33), settings=settings)
        qf1, qf2 = r.summary["QF1"], r.summary["QF2"]
        ref = ref or (qf1, qf2)
        print(f"{label:16s} {r.status}  QF1 {qf1:.5f} ({100 * (qf1 / ref[0] - 1):+.2f} %)  "
              f"QF2 {qf2:.4f} ({100 * (qf2 / ref[1] - 1):+.2f} %)  steps {r.summary['steps']}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--track", nargs="+", default=["flexible_discrete", "flexible_massless"],
                        help="tracks measured in turn, the first the reference")
    parser.add_argument("--tol", type=float, default=DEFAULTS.absolute_tolerance,
                        help="DOPRI5 tolerances")
    parser.add_argument("--max-step", type=float, default=DEFAULTS.max_step,
                        help="DOPRI5's largest step [s] (the design studies on the massless "
                        "track: 0.004)")
    parser.add_argument("--convergence", action="store_true")
    parser.add_argument("--vehicle", default=None,
                        help="a built-in vehicle to measure against the freight car")
    args = parser.parse_args()
    if args.convergence:
        convergence(args)
    elif args.vehicle:
        vehicle_ratio(args)
    else:
        speed_runs(args)


if __name__ == "__main__":
    main()
