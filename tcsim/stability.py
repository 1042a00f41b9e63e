"""Running stability of the vehicle on straight track: linear eigen-analysis and the nonlinear
(limit-cycle) scan.

Linear: the Exudyn vehicle-track system of :mod:`tcsim.model.assembly` at speed V, linearized
about its steady centred motion on a straight (the static equilibrium carried along at V, the
wheelsets rolling freely). The state is the perturbation of that motion, per rigid body the
global displacement dp, a small global rotation dtheta (R = exp(dtheta~) R_ref(t), R_ref the
steadily spinning reference), the velocity dv and the global angular velocity domega
(omega = omega_ref + domega), then the track masses' coordinates and velocities. Its
kinematics is exact to first order, dtheta' = domega + omega_ref x dtheta (the spin carries a
roll into a yaw rate and back: the wheelset's gyroscopic coupling); its dynamics are central
finite differences of the system's own right-hand side (Exudyn's ODE2 residual with the contact
user function, divided by the constant mass matrix of the rigid bodies and track masses). On a
straight the motion is invariant under translation along the track and under the wheelset's
spin angle (axisymmetric wheelsets, spring frames that do not spin), so this Jacobian is the
linear system of every instant. The wheelsets' spin angles are cyclic (no force depends on them)
and are left out of the state: their zero eigenvalues would only spoil the eigenvectors.
Eigenvalues: scipy.linalg.eig. (Exudyn's own ComputeLinearizedSystem does take the contact user
function in, but it differentiates in the system's coordinates about the instant's state, where
the spinning wheelsets' rotation vectors are no steady state; its ComputeODE2Eigenvalues gives
the real eigenvalues of the undamped M, K problem, which has no hunting.)

The wheel-rail contact (S1002 / 60E1) is nonlinear: this is the tangent at the centred state,
the contact geometry's slope at y = 0 (for the default 1435 mm set-up the equivalent conicity of
amplitudes below the contact-point jump at 0.2 mm, about 0.11). No linearization "at an
amplitude" is offered: the harmonic linearization of the wheelsets' lateral columns along the
rigid contact's path was tried, and the elastic multi-point contact's yaw moment along that path
is only 0.54 (0.5 mm) to 0.44 (2 mm) of what the rigid pair's equivalent conicity predicts (the
jump is smeared by the load sharing of the two contacts), so its frequencies missed Klingel's
with that conicity by 30-35 %. Amplitude-dependent behaviour is the nonlinear scan's.

The hunting mode is the least damped of the oscillatory modes below HUNTING_MAX_FREQUENCY in
which the wheelsets' lateral, roll and yaw motion has a share of at least WHEELSET_SHARE_MIN
(the wheelsets' in-phase and anti-phase kinematic modes and the car body's lateral modes they
drive; not the vertical, pitch and longitudinal modes, where that share is nil); the linear
critical speed is where its damping ratio crosses zero (linear interpolation between speeds).

Klingel's kinematic wheelset: f = V / (2 pi) sqrt(lambda / (r0 b0)), lambda the equivalent
conicity, r0 the rolling radius and b0 half the distance of the running circles.

Nonlinear: runs of :func:`tcsim.simulate.simulate` on the straight from the centred static
state, the leading wheelset displaced by a small and by a large disturbance; the motion left at
the end of the run (:class:`Motion`, over the last WINDOW metres) is a cycle if it has not
decayed, "flange" if it reaches the flange root. The nonlinear critical speed is the lowest
speed of the scan with a cycle after either disturbance.

The same in a circular arc (:class:`Arc`: a study's R, cant and transition curve), judged over
the run's length with both wheelsets in the arc. The small disturbance enters the arc through
the transition curve, from the exact steady state on the straight 5 m before it: that is how the
car reaches its arc in service, and the only start here that is the arc's quasi-static curving
state up to the disturbance (a start in the arc places the car centred on the track, about 2 mm
beside its curving position for R = 1200 m, ten times the small disturbance). The large one
starts in the arc itself, the leading wheelset that far from the track centre towards the inner
rail (entered through the transition curve it would partly decay before the arc). Bad input of
the entry point (``python -m tcsim.stability``) is an error message and exit code 2, before
anything is written; its files are written atomically (:mod:`tcsim.atomic`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import scipy.linalg

from tcsim.atomic import atomic_path, write_atomic
from tcsim.geometry import Route, TransitionCurve, standard_curve
from tcsim.model.assembly import VehicleTrackSystem, rotation_matrix
from tcsim.model.parameters import builtin

HUNTING_MAX_FREQUENCY = 15.0  # Hz: above lie the track masses on their springs and the Hertz modes
WHEELSET_SHARE_MIN = 0.05
STRAIGHT_LENGTH = 60.0        # m, the straight of the linearization's route
H_POSITION = 1e-7             # m and rad, finite-difference steps
H_VELOCITY = 1e-6             # m/s and rad/s


def straight_route(length):
    """A route whose first `length` metres are straight (the curve after it is never reached)."""
    return Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73), straight_length=length,
                 arc_length=10.0)


def free_wheelsets(vehicle):
    """The vehicle with its primary suspension free in the horizontal plane (longitudinal and
    lateral stiffness 1 N/m, no damping): its wheelsets run as free wheelsets under the car
    body's load, carried by the vertical springs."""
    k, c = vehicle.suspension_stiffness, vehicle.suspension_damping
    return replace(vehicle, suspension_stiffness=(1.0, 1.0, k[2]),
                   suspension_damping=(0.0, 0.0, c[2]))


def klingel_frequency(speed, conicity, rolling_radius, half_base):
    """Klingel's kinematic hunting frequency [Hz] of a free wheelset: speed [m/s], equivalent
    conicity [-], rolling radius r0 [m], half the running circles' distance b0 [m]."""
    return speed / (2 * math.pi) * math.sqrt(conicity / (rolling_radius * half_base))


@dataclass
class Mode:
    """One eigenvalue of the linearized system: eigenvalue [1/s], frequency [Hz], damping ratio
    [-], share of the wheelsets' lateral, roll and yaw motion in its eigenvector [-]."""

    eigenvalue: complex
    frequency: float
    damping_ratio: float
    wheelset_share: float


class Linearization:
    """The linear system of the vehicle on a straight at speed [m/s] (module docstring).

    vehicle, track: parameter objects. ``matrix`` is the state matrix A (x' = A x),
    ``labels`` name its states, ``half_base`` is b0 [m].
    """

    def __init__(self, vehicle, track, speed):
        self.speed = float(speed)
        system = self.system = VehicleTrackSystem(straight_route(STRAIGHT_LENGTH), vehicle,
                                                  track, speed, 0.5 * STRAIGHT_LENGTH)
        # the reference orientations are the identity up to the static equilibrium's small
        # rotations, which add to dtheta (errors of second order)
        self.offsets = range(0, system.track_base, 6)       # the rigid bodies' nodes
        rotations = [o + k for o in self.offsets for k in (3, 4, 5)]
        if np.max(np.abs(system.q0[rotations])) > 1e-6:
            raise RuntimeError("the linearization needs the bodies unrotated at the start")
        self.n = system.n
        # the reference angular velocities, global
        self.omega_ref = [rotation_matrix(system.q0[o + 3:o + 6]) @ system.v0[o + 3:o + 6]
                          for o in self.offsets]
        labels = _labels(system)
        spins = {f"ws{j + 1}_pitch" for j in range(system.wheelsets)}
        spins |= {f"track_y_int_{j + 1}" for j in range(system.wheelsets)}  # nothing sees them
        keep = [i for i, name in enumerate(labels) if name not in spins]
        self.labels = [labels[i] for i in keep]
        self.matrix = self._jacobian()[np.ix_(keep, keep)]
        self.half_base = system.contact.half_base
        # Exudyn keeps a system's memory until its container is reset
        system.SC.Reset()
        del self.system

    # -- right-hand side in perturbation coordinates -----------------------------------------
    def _rhs(self, x):
        """x' of the perturbation state x (2 n,)."""
        n, system = self.n, self.system
        dq, dv = x[:n], x[n:]
        q = system.q0 + dq
        v = system.v0 + dv
        rotations = []
        for k, o in enumerate(self.offsets):
            R = rotation_matrix(q[o + 3:o + 6])
            rotations.append(R)
            v[o + 3:o + 6] = R.T @ (self.omega_ref[k] + dv[o + 3:o + 6])  # local angular velocity
        a = system.accelerations(q, v)
        out = np.empty(2 * n)
        out[:n] = dv
        out[n:] = a
        for k, o in enumerate(self.offsets):
            out[o + 3:o + 6] = dv[o + 3:o + 6] + np.cross(self.omega_ref[k], dq[o + 3:o + 6])
            out[n + o + 3:n + o + 6] = rotations[k] @ a[o + 3:o + 6]
        return out

    def _jacobian(self):
        n = self.n
        steps = np.concatenate([np.full(n, H_POSITION), np.full(n, H_VELOCITY)])
        J = np.empty((2 * n, 2 * n))
        for j in range(2 * n):
            e = np.zeros(2 * n)
            e[j] = steps[j]
            J[:, j] = (self._rhs(e) - self._rhs(-e)) / (2 * steps[j])
        return J

    # -- modes -----------------------------------------------------------------------------------
    def modes(self):
        """Oscillatory modes (one of each conjugate pair), lowest frequency first."""
        values, vectors = scipy.linalg.eig(self.matrix)
        displacements = [i for i, name in enumerate(self.labels) if not name.endswith("_t")]
        lateral = np.array([self.labels[i].startswith("ws") and self.labels[i][4:] in
                            ("y", "roll", "yaw") for i in displacements])
        angle = np.array([self.labels[i].endswith(("roll", "pitch", "yaw"))
                          for i in displacements])
        # angles weighted by b0 to compare them with displacements in metres
        weight = np.where(angle, self.half_base, 1.0)
        out = []
        for lam, vec in zip(values, vectors.T):
            if lam.imag <= 1e-6:
                continue
            u2 = (np.abs(vec[displacements]) * weight) ** 2
            out.append(Mode(complex(lam), float(lam.imag / (2 * math.pi)),
                            float(-lam.real / abs(lam)), float(u2[lateral].sum() / u2.sum())))
        return sorted(out, key=lambda m: m.frequency)

    def hunting(self):
        """The hunting mode (module docstring)."""
        return hunting(self.modes())


def _labels(system):
    """Names of the system's coordinates (contact-object order) and then of their rates."""
    bodies = (["body"] + [f"ws{j + 1}" for j in range(system.wheelsets)]
              + [f"bogie{k + 1}" for k in range(system.bogies)])
    names = [f"{body}_{c}" for body in bodies for c in ("x", "y", "z", "roll", "pitch", "yaw")]
    if system.flexible:
        names += [f"{kind}_{j + 1}{side}" for j in range(system.wheelsets)
                  for kind, side in (("rail_z", "L"), ("rail_z", "R"), ("track_y", ""))]
    rates = [name + "_t" for name in names]
    if system.massless:     # the lateral elements: coordinates whose rates are displacements
        names += [f"track_y_int_{j + 1}" for j in range(system.wheelsets)]
        rates += [f"track_y_{j + 1}" for j in range(system.wheelsets)]
    return names + rates


def dopri5_step_limit(eigenvalues):
    """The largest step [s] at which DOPRI5 stays stable on every eigenvalue [1/s]: h |lambda|
    on each one's ray to the boundary |R(z)| = 1 of its stability polynomial (the 5th-order
    Taylor polynomial plus z^6 / 600), by bisection; inf if none has a negative real part."""
    def grows(z):
        return abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24 + z**5 / 120 + z**6 / 600) > 1.0
    limit = math.inf
    for lam in np.asarray(eigenvalues, dtype=complex):
        if not lam.real < 0.0:
            continue
        lo, hi = 0.0, 10.0 / abs(lam)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if grows(mid * lam) else (mid, hi)
        limit = min(limit, lo)
    return limit


def lateral_modes(modes):
    """The modes below HUNTING_MAX_FREQUENCY with a wheelset share of at least
    WHEELSET_SHARE_MIN (module docstring)."""
    return [m for m in modes
            if m.frequency < HUNTING_MAX_FREQUENCY and m.wheelset_share >= WHEELSET_SHARE_MIN]


def hunting(modes):
    """The hunting mode among the modes of one speed: the least damped lateral mode."""
    return min(lateral_modes(modes), key=lambda m: m.damping_ratio)


def linear_scan(vehicle, track, speeds):
    """The modes (:meth:`Linearization.modes`) at each speed [m/s]."""
    return [Linearization(vehicle, track, v).modes() for v in speeds]


def linear_critical_speed(speeds, damping_ratios):
    """Lowest speed [as given] at which the damping ratio crosses from > 0 to <= 0, linearly
    interpolated between neighbouring speeds (sorted here); None if it never does, the first
    speed if the motion is unstable there already."""
    order = np.argsort(speeds)
    v = np.asarray(speeds, dtype=float)[order]
    z = np.asarray(damping_ratios, dtype=float)[order]
    if z[0] <= 0:
        return float(v[0])
    for k in range(1, len(v)):
        if z[k] <= 0:
            return float(v[k - 1] + (v[k] - v[k - 1]) * z[k - 1] / (z[k - 1] - z[k]))
    return None


# -- nonlinear: the sustained motion after a disturbance ---------------------------------------
SMALL_DISTURBANCE = 0.2e-3    # m: below the default set-up's contact-point jump (0.2-0.25 mm)
LARGE_DISTURBANCE = 5e-3      # m: onto the flange root (S1002 flange contact from 6.3 mm)
RUN_LENGTH = 200.0            # m of straight the car body runs
WINDOW = 20.0                 # m: amplitudes are taken over the last two windows of the run
MIN_AMPLITUDE = 0.1e-3        # m: a smaller motion is no cycle
SUSTAINED_GROWTH = 0.9        # growth per WINDOW of a sustained motion: a cycle's beating
#                               between the wheelsets' two modes scatters its fit by +-5 %
FLANGE_ROOT_ANGLE = math.radians(10.0)  # S1002 / 60E1 tread contacts stay below 6 deg up to
#                                         4 mm, the flange root starts at 17 deg (5 mm)
CYCLES = ("none", "small", "flange")


@dataclass
class Motion:
    """The lateral motion at the end of a run on a straight, of the worse wheelset.

    amplitude [m]: half its peak-to-peak lateral displacement over the last WINDOW metres;
    growth [-]: the factor by which its amplitude grows over WINDOW metres at the end of the
    run; frequency [Hz] of that motion (nan if it hardly oscillates); contact_angle [rad]: the
    largest of any wheel over the last window; cycle: "none" (below MIN_AMPLITUDE or decaying),
    "small" (a sustained cycle on the treads) or "flange" (one reaching the flange root, or a
    run that derailed); status: the run's; offsets [m]: the mean lateral coordinates of the
    leading and the trailing wheelset over the last window (to the left +; in a left-hand arc
    the quasi-static curving position lies towards the outer, right rail: < 0).
    """

    amplitude: float
    growth: float
    frequency: float
    contact_angle: float
    cycle: str
    status: str = "ok"
    offsets: tuple = (0.0, 0.0)


def sustained_motion(ts, window=WINDOW, status="ok") -> Motion:
    """:class:`Motion` of a run's time series (columns t, s, ws1_y, ws2_y, ..., gamma_max_*;
    SI): the worse of its wheelsets.

    The growth and the frequency come from the second half of the run: the peaks of the half
    cycles between the crossings of the mean, their logarithm fitted by a straight line over s
    (which averages the beating of the wheelsets' two modes of close frequencies); with fewer
    than four half cycles, from the amplitudes of the last two windows. A run that derailed
    before two windows is a flange cycle over what it ran.
    """
    s, t = np.asarray(ts["s"]), np.asarray(ts["t"])
    last = s > s[-1] - window
    before = (s > s[-1] - 2 * window) & ~last
    if not before.any():
        if status != "derailed":
            raise ValueError(f"the run ({s[-1] - s[0]:.1f} m) is shorter than two windows of "
                             f"{window} m")
        last = np.ones_like(s, dtype=bool)   # derailed at once: the whole run is its motion
    wheelsets = [k for k in ts if re.fullmatch(r"ws\d+_y", k)]
    amp = {k: 0.5 * np.ptp(np.asarray(ts[k])[last]) for k in wheelsets}
    offsets = tuple(float(np.mean(np.asarray(ts[k])[last])) for k in ("ws1_y", "ws2_y"))
    worse = max(amp, key=amp.get)
    amplitude = amp[worse]
    half = s > 0.5 * (s[0] + s[-1])
    y = np.asarray(ts[worse])[half]
    y = y - y.mean()
    cross = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1])) + 1
    if len(cross) >= 5:
        peaks = [(np.argmax(np.abs(y[a:b])) + a) for a, b in zip(cross[:-1], cross[1:])]
        slope = np.polyfit(s[half][peaks], np.log(np.abs(y[peaks])), 1)[0]
        growth = math.exp(slope * window)
        th = t[half]
        frequency = 0.5 * (len(cross) - 1) / (th[cross[-1]] - th[cross[0]])
    else:
        growth = (amplitude / max(0.5 * np.ptp(np.asarray(ts[worse])[before]), 1e-12)
                  if before.any() else math.inf)
        frequency = math.nan
    angle = max(float(np.max(np.asarray(ts[k])[last])) for k in ts
                if k.startswith("gamma_max_"))
    if status == "derailed" or (amplitude >= MIN_AMPLITUDE and angle >= FLANGE_ROOT_ANGLE):
        cycle = "flange"
    elif amplitude >= MIN_AMPLITUDE and growth >= SUSTAINED_GROWTH:
        cycle = "small"
    else:
        cycle = "none"
    return Motion(float(amplitude), float(growth), float(frequency), angle, cycle, status,
                  offsets)


@dataclass(frozen=True)
class Arc:
    """A circular arc for the nonlinear runs: the transition curve that leads into it (its R
    [m] and cant H [m] are the arc's) and the line the cant turns about ("inner" or "centre",
    as in :class:`tcsim.geometry.Route`)."""

    curve: TransitionCurve
    cant_pivot: str = "inner"

    def describe(self):
        return f"R = {self.curve.R:g} m, cant {1e3 * self.curve.H:g} mm"


ENTRY_STRAIGHT = 20.0   # m of straight before the arc route's TC (a run starts 5 m before it;
#                         longer for a long vehicle)


def arc_series(vehicle, track, speed, disturbance, arc, length=RUN_LENGTH, through_tc=True,
               settings=None):
    """The time series (:mod:`tcsim.simulate` columns, SI) of a run in the arc at speed [m/s]
    while the car body runs `length` metres with both wheelsets in it, and the run's status.

    through_tc: the run starts on the straight 5 m before the transition curve, the leading
    wheelset `disturbance` [m] out of the steady state, and enters the arc through it (the
    series starts where both wheelsets are in the arc); otherwise it starts in the arc, the car
    centred on the track and its leading wheelset `disturbance` to the left (module
    docstring). settings: further SimulationSettings fields."""
    from tcsim.simulate import simulate

    a = vehicle.semi_wheelbase
    arc_length = length + 2 * a + 10.0
    margin = 1.0      # m: a start in the arc puts the body's centre a + margin into it
    # room for the whole car on the straight 5 m before the TC (a coach's 21.6 m)
    entry = max(ENTRY_STRAIGHT, 2 * a + 5.0 + margin)
    route = Route(arc.curve, entry, arc_length, reverse=not through_tc,
                  cant_pivot=arc.cant_pivot, s0=vehicle.contact_distance)
    s_arc = route.tc_end + a if through_tc else a + margin
    settings = dict(settings or {}, disturbance=disturbance, end_s=s_arc + length,
                    start_margin=margin)
    r = simulate(route, vehicle, track, speed, settings=settings)
    if r.status == "failed" or not r.timeseries:
        raise RuntimeError(f"run in the arc at {speed * 3.6:.1f} km/h failed: {r.reason}")
    keep = np.asarray(r.timeseries["s"]) >= s_arc - 1e-9
    return {k: np.asarray(v)[keep] for k, v in r.timeseries.items()}, r.status


def disturbed_run(vehicle, track, speed, disturbance, length=RUN_LENGTH, settings=None,
                  arc=None, through_tc=True):
    """:class:`Motion` after a run of `length` metres at speed [m/s] whose leading wheelset
    starts `disturbance` [m] out of centre: on a straight, or in the :class:`Arc` `arc`
    (:func:`arc_series`); settings: further SimulationSettings fields."""
    from tcsim.simulate import simulate

    if arc is not None:
        series, status = arc_series(vehicle, track, speed, disturbance, arc, length, through_tc,
                                    settings)
        return sustained_motion(series, status=status)
    settings = dict(settings or {}, disturbance=disturbance, end_s=length)
    # the straight runs on past the leading wheelset's last position (a run that reached the
    # curve would start just before it, simulate.run_span)
    extra = max(10.0, vehicle.semi_wheelbase + 5.0)
    r = simulate(straight_route(length + extra), vehicle, track, speed, settings=settings)
    if r.status == "failed" or not r.timeseries:
        raise RuntimeError(f"run at {speed * 3.6:.1f} km/h failed: {r.reason}")
    return sustained_motion(r.timeseries, status=r.status)


def nonlinear_critical_speed(speeds, motions):
    """Lowest speed with a sustained cycle (small or flange) in any of its motions: speeds and,
    for each, a list of :class:`Motion`; None if there is none."""
    cyclic = [v for v, ms in zip(speeds, motions) if any(m.cycle != "none" for m in ms)]
    return min(cyclic) if cyclic else None


# -- the study: table, figures, entry point ----------------------------------------------------
LINEAR_FROM_KMH = 10.0
LINEAR_STEP_KMH = 2.5
COLUMNS = ("speed_kmh", "amplitude_mm", "frequency_hz", "damping_ratio", "cycle", "track",
           "amplitude_small_mm", "amplitude_large_mm", "cycle_small", "cycle_large",
           "offset_ws1_mm", "offset_ws2_mm")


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
            motion = disturbed_run(vehicle, track, v / 3.6, d, length, **where)
        except BaseException:  # Ctrl-C too: the bar goes
            task.close()
            raise
        task.step(f"stability: {v:g} km/h, {1e3 * d:g} mm disturbance"
                  + (" in the arc" if where else " on the straight"))
        return motion

    grid = np.arange(LINEAR_FROM_KMH, speeds[-1] + 1e-9, linear_step_kmh)
    linear_speeds = sorted(set(speeds) | {round(float(v), 9) for v in grid})
    modes = dict(zip(linear_speeds,
                     linear_scan(vehicle, track, [v / 3.6 for v in linear_speeds])))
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


def write_csv(rows, path):
    """stability.csv, written atomically: one row per speed and track, COLUMNS; numbers with 6
    significant digits."""
    lines = [",".join(COLUMNS)]
    for row in rows:
        lines.append(",".join(f"{row[c]:.6g}" if isinstance(row[c], float) else str(row[c])
                              for c in COLUMNS))
    write_atomic(path, "\n".join(lines) + "\n")


def bifurcation_figure(rows, critical=None, arc=None):
    """Amplitude of the worse wheelset at the end of the run [mm] over speed after the small
    and the large disturbance, on the straight and in the arc (if its rows are there), filled
    where it is a sustained cycle (the bifurcation diagram), and the linear hunting damping
    ratio beneath. arc: the :class:`Arc` of the arc's rows, for the legend."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 6), layout="constrained")
    ax, az = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    straight = [r for r in rows if r["track"] == "straight"]
    styles = {("straight", "small"): ("o", "tab:blue"), ("straight", "large"): ("s", "tab:orange"),
              ("arc", "small"): ("^", "tab:green"), ("arc", "large"): ("D", "tab:purple")}
    plotted = False
    for (where, which), (marker, colour) in styles.items():
        sel = [r for r in rows if r["track"] == where and r["cycle"]]
        place = "straight" if where == "straight" else (arc.describe() if arc else "arc")
        for cyclic in (True, False):
            part = [r for r in sel if (r["cycle_" + which] != "none") == cyclic]
            if part:
                ax.plot([r["speed_kmh"] for r in part],
                        [r[f"amplitude_{which}_mm"] for r in part], marker, color=colour,
                        fillstyle="full" if cyclic else "none",
                        label=f"{place}, after the {which} disturbance"
                        + ("" if cyclic else ": decaying"))
                plotted = True
    if plotted:
        ax.legend(loc="upper left", fontsize="small")
    ax.set_ylabel("amplitude at the end of the run [mm]")
    az.plot([r["speed_kmh"] for r in straight], [r["damping_ratio"] for r in straight], "k.-")
    az.axhline(0.0, color="grey", lw=0.8)
    az.set_ylabel("linear damping ratio [-]")
    az.set_xlabel("speed [km/h]")
    for key, style in (("linear_kmh", "--"), ("nonlinear_kmh", ":"),
                       ("nonlinear_arc_kmh", "-.")):
        if critical and critical.get(key) is not None:
            for a in (ax, az):
                a.axvline(critical[key], color="tab:red", ls=style, lw=1)
    ax.set_title("Lateral stability on straight track" + (" and in the arc" if arc else ""))
    return fig


def root_locus_figure(modes):
    """The lateral modes' eigenvalues (real part [1/s] against frequency [Hz]) coloured by
    speed, the hunting mode of each speed ringed; modes: {speed [km/h]: modes}."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 5), layout="constrained")
    ax = fig.subplots()
    speeds_kmh = list(modes)
    for v, ms in modes.items():
        lat = lateral_modes(ms)
        points = ax.scatter([m.eigenvalue.real for m in lat], [m.frequency for m in lat],
                            c=[v] * len(lat), vmin=min(speeds_kmh), vmax=max(speeds_kmh),
                            cmap="viridis", s=14)
        h = hunting(ms)
        ax.plot(h.eigenvalue.real, h.frequency, "o", color="tab:red", fillstyle="none", ms=8)
    fig.colorbar(points, ax=ax, label="speed [km/h]")
    ax.axvline(0.0, color="grey", lw=0.8)
    ax.set_xlabel("real part of the eigenvalue [1/s]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Root locus of the lateral modes (hunting mode ringed)")
    return fig


def _parameter_file(kind, name):
    path = Path(name)
    return path if path.suffix in (".yaml", ".yml") or path.exists() else builtin(kind, name)


def write_results(out, vehicle, track, speeds_kmh, nonlinear=True, length=RUN_LENGTH,
                  small=SMALL_DISTURBANCE, large=LARGE_DISTURBANCE,
                  linear_step_kmh=LINEAR_STEP_KMH, arc=None, progress=True):
    """The analysis of :func:`stability_table` (same arguments; disturbances [m]) into the
    folder `out` (created): stability.csv, stability.json (critical speeds and set-up),
    bifurcation.png and root_locus.png, each written atomically; prints the table's rows."""
    import json

    speeds = sorted(speeds_kmh)
    rows, modes, critical = stability_table(vehicle, track, speeds, nonlinear, length, small,
                                            large, linear_step_kmh, arc, progress)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, out / "stability.csv")
    arc_info = None if arc is None else dict(R_m=arc.curve.R, cant_mm=1e3 * arc.curve.H,
                                             tc_degree=getattr(arc.curve, "degree", None),
                                             tc_family=getattr(arc.curve, "family", None),
                                             tc_length_m=arc.curve.l0,
                                             cant_pivot=arc.cant_pivot)
    write_atomic(out / "stability.json", json.dumps(dict(
        critical, vehicle=vehicle.name, track=track.name, speeds_kmh=speeds, arc=arc_info,
        small_disturbance_mm=1e3 * small, large_disturbance_mm=1e3 * large,
        run_length_m=length, linear_speeds_kmh=list(modes),
        linear_damping_ratio=[hunting(ms).damping_ratio for ms in modes.values()],
        linear_frequency_hz=[hunting(ms).frequency for ms in modes.values()]), indent=2))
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


def main(argv=None):
    """python -m tcsim.stability --speed KMH [--speed KMH ...] --out DIR: stability.csv,
    stability.json (critical speeds), bifurcation.png and root_locus.png in DIR."""
    import argparse
    import sys

    from tcsim.model.parameters import load_track, load_vehicle
    from tcsim.study.options import option_number  # the ranges of tcsim stability's numbers

    parser = argparse.ArgumentParser(prog="python -m tcsim.stability",
                                     description=main.__doc__.split(":")[0])
    parser.add_argument("--speed", type=option_number("stability --speed"), action="append", required=True,
                        help="speed [km/h], repeatable")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--vehicle", default="freight_2axle", help="vehicle file or name")
    parser.add_argument("--track", default="flexible_discrete", help="track file or name")
    parser.add_argument("--length", type=option_number("--length"), default=RUN_LENGTH,
                        help="run per disturbance on the straight and in the arc [m]")
    parser.add_argument("--small-mm", type=option_number("--small-mm"), default=1e3 * SMALL_DISTURBANCE)
    parser.add_argument("--large-mm", type=option_number("--large-mm"), default=1e3 * LARGE_DISTURBANCE)
    parser.add_argument("--arc", type=float, nargs=3, metavar=("R_M", "CANT_MM", "L0_M"),
                        help="also run in a circular arc of radius R_M and cant CANT_MM, "
                        "entered through a Bloss transition curve of length L0_M")
    parser.add_argument("--linear-only", action="store_true", help="no nonlinear runs")
    parser.add_argument("--linear-step", type=option_number("--linear-step"), default=LINEAR_STEP_KMH,
                        help="speed step of the linear analysis [km/h]")
    args = parser.parse_args(argv)
    try:
        if not args.length >= 2 * WINDOW + 10.0:
            raise ValueError(f"--length: at least {2 * WINDOW + 10.0:g} m, got {args.length}")
        if not 0 < args.small_mm < args.large_mm < 20.0:
            raise ValueError("--small-mm, --large-mm: need 0 < small < large < 20 mm")
        vehicle = load_vehicle(_parameter_file("vehicle", args.vehicle))
        track = load_track(_parameter_file("track", args.track))
        arc = None
        if args.arc:
            radius, cant_mm, l0 = args.arc
            if not (50 <= radius <= 1e5 and 1 <= l0 <= 2000  # the study keys' R and l0
                    and 0 <= 1e-3 * cant_mm < 0.5 * vehicle.contact_distance):
                raise ValueError(f"--arc: need R_M in [50, 1e5], L0_M in [1, 2000] and 0 <= "
                                 f"CANT_MM < half the "
                                 f"contact distance, got {radius:g} {cant_mm:g} {l0:g}")
            arc = Arc(standard_curve(degree=5, R=radius, H=1e-3 * cant_mm, l0=l0))
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    write_results(args.out, vehicle, track, args.speed, not args.linear_only, args.length,
                  1e-3 * args.small_mm, 1e-3 * args.large_mm, args.linear_step, arc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
