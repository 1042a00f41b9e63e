"""Nonlinear stability: the sustained (limit-cycle) motion after a disturbance.

Runs of :func:`tcsim.simulate.simulate` on the straight from the centred static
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
rail (entered through the transition curve it would partly decay before the arc).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from tcsim.geometry import Route, TransitionCurve
from tcsim.stability.linear import straight_route
from tcsim.units import kmh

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
        raise RuntimeError(f"run in the arc at {kmh(speed):.1f} km/h failed: {r.reason}")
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
        raise RuntimeError(f"run at {kmh(speed):.1f} km/h failed: {r.reason}")
    return sustained_motion(r.timeseries, status=r.status)


def nonlinear_critical_speed(speeds, motions):
    """Lowest speed with a sustained cycle (small or flange) in any of its motions: speeds and,
    for each, a list of :class:`Motion`; None if there is none."""
    cyclic = [v for v, ms in zip(speeds, motions) if any(m.cycle != "none" for m in ms)]
    return min(cyclic) if cyclic else None
