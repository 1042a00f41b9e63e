"""P_CT, comfort on curve transitions (EN 12299:2009, clause 7), from the car body's motion.

P_CT is the percentage of passengers who feel a curve transition as uncomfortable:

    P_CT = max(0, A |y''| + B |y'''| - C) + D |phi'|^E          [%]

from three peaks taken over the transition curve (TC) as the car body passes it (7.6,
"Definition of intermediate quantities"):

    |y''|   largest 1 s mean of the lateral acceleration in the car body's floor plane [m/s^2],
            from the instant t1 the body enters the TC to 1.6 s after the instant t2 it leaves;
    |y'''|  largest lateral jerk [m/s^3]: the difference of two 1 s means of y'' 1 s apart,
            divided by 1 s, from t1 - 1.6 s to t2;
    |phi'|  largest 1 s mean of the car body's roll velocity to the horizontal [deg/s in the
            standard's formula], from t1 - 1.6 s to t2.

Constants (EN 12299:2009, clause 7; the values ENV 12299:1999 published)::

    posture    A [%/(m/s^2)]  B [%/(m/s^3)]  C [%]   D [%/(deg/s)^E]  E [-]
    standing   28.54          20.69          11.1    0.185            2.283
    seated      8.97           9.68           5.9    0.120            1.626

The functions here take SI units (m/s^2, m/s^3, rad/s) and convert the roll velocity to deg/s
inside. The 1 s means are the standard's smoothing of the signals: a 1 s moving mean passes
the quasi-static motion of a TC (several seconds long) and attenuates the car body's
oscillations above about 0.5 Hz (-3 dB at 0.44 Hz, zero at 1 Hz). No filter is applied before
them (a simulation has no measuring chain); on Route 1 (Bloss, 87.33 km/h) a causal 2nd-order
low-pass at 2 Hz before them changes P_CT by +0.05 %, one at 0.5 Hz by -11 %.

The lateral term near the balanced speed: |y''| is small there and A |y''| + B |y'''| stays
below C, so P_CT is then the roll term alone, which the cant ramp (the geometry) sets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: posture -> (A, B, C, D, E) of EN 12299:2009, clause 7 (units in the module docstring)
CONSTANTS = {
    "standing": (28.54, 20.69, 11.1, 0.185, 2.283),
    "seated": (8.97, 9.68, 5.9, 0.120, 1.626),
}
POSTURES = tuple(CONSTANTS)
WINDOW = 1.0      # s, the standard's mean and jerk base
LOOKBACK = 1.6    # s, the evaluation interval's extension before t1 (jerk, roll) / after t2 (y'')
FOLLOW = LOOKBACK + 0.5 * WINDOW  # s, how long past t2 a run must go for P_CT (y'' 1 s means)


def pct_terms(lateral_acceleration, lateral_jerk, roll_velocity, posture="standing"):
    """The two terms of P_CT [%]: (lateral, roll).

    lateral = max(0, A |y''| + B |y'''| - C), roll = D |phi'|^E; peaks in SI units:
    lateral_acceleration [m/s^2], lateral_jerk [m/s^3], roll_velocity [rad/s].
    """
    if posture not in CONSTANTS:
        raise ValueError(f"posture must be one of {POSTURES}, got {posture!r}")
    A, B, C, D, E = CONSTANTS[posture]
    values = [float(x) for x in (lateral_acceleration, lateral_jerk, roll_velocity)]
    if not all(math.isfinite(x) for x in values):
        raise ValueError(f"P_CT peaks must be finite, got {values}")
    acc, jerk, roll = (abs(x) for x in values)
    lateral = max(0.0, A * acc + B * jerk - C)
    return lateral, D * math.degrees(roll) ** E


def pct_from_peaks(lateral_acceleration, lateral_jerk, roll_velocity, posture="standing") -> float:
    """P_CT [%] of EN 12299:2009 (clause 7) from the peaks |y''| [m/s^2], |y'''| [m/s^3] and
    |phi'| [rad/s] (converted to deg/s inside) for "standing" or "seated" passengers."""
    return sum(pct_terms(lateral_acceleration, lateral_jerk, roll_velocity, posture))


@dataclass(frozen=True)
class PCTPeaks:
    """The peaks P_CT is taken from and where: lateral_acceleration [m/s^2], lateral_jerk
    [m/s^3], roll_velocity [rad/s]; t1, t2 [s]: the car body's centre at the TC's start and
    end; jerk_from [s]: start of the jerk and roll interval (t1 - 1.6 s)."""

    lateral_acceleration: float
    lateral_jerk: float
    roll_velocity: float
    t1: float
    t2: float
    jerk_from: float

    def pct(self, posture="standing") -> float:
        return pct_from_peaks(self.lateral_acceleration, self.lateral_jerk, self.roll_velocity,
                              posture)

    def terms(self, posture="standing"):
        return pct_terms(self.lateral_acceleration, self.lateral_jerk, self.roll_velocity,
                         posture)


def _running_integral(t, x):
    return np.concatenate(([0.0], np.cumsum(0.5 * (x[1:] + x[:-1]) * np.diff(t))))


def moving_mean(t, x, at, window=WINDOW):
    """Mean of x(t) (linear between samples) over [at - window/2, at + window/2]."""
    integral = _running_integral(t, x)
    half = 0.5 * window
    return (np.interp(at + half, t, integral) - np.interp(at - half, t, integral)) / window


def pct_peaks_of_signals(t, lateral_acceleration, roll_angle, t1, t2, dt=None) -> PCTPeaks:
    """The peaks of P_CT from sampled signals (EN 12299:2009, 7.6).

    t [s] increasing; lateral_acceleration [m/s^2] in the car body's floor plane; roll_angle
    [rad] of the car body to the horizontal; t1, t2 [s]: the body at the TC's start and end.
    The peaks are searched on a grid of step dt [s] (default: the median sampling step).
    The time series must reach t2 + 2.1 s (the 1 s means of y'' over the interval) and start
    no later than t1. A run that starts on the straight less than 2.6 s before the TC (the
    look-back of 1.6 s and the 1 s jerk's base) is taken to start in the straight's steady
    motion, as tcsim's runs do: before its first sample both signals keep that sample's value,
    so every interval is the standard's whole one.
    """
    t = np.asarray(t, dtype=float)
    acc = np.asarray(lateral_acceleration, dtype=float)
    roll = np.asarray(roll_angle, dtype=float)
    if t.ndim != 1 or t.size < 3 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a strictly increasing 1-D array of at least 3 samples")
    if acc.shape != t.shape or roll.shape != t.shape:
        raise ValueError("lateral_acceleration and roll_angle must have the shape of t")
    if not (np.all(np.isfinite(acc)) and np.all(np.isfinite(roll))):
        raise ValueError("the P_CT signals hold non-finite values")
    if not t2 > t1:
        raise ValueError(f"t2 = {t2} s must be after t1 = {t1} s")
    half = 0.5 * WINDOW
    acc_lo, acc_hi = t1, t2 + LOOKBACK
    if t[0] > acc_lo + 1e-9 or t[-1] < acc_hi + half - 1e-9:
        raise ValueError(
            f"the time series covers t = {t[0]:.3f}..{t[-1]:.3f} s; P_CT needs "
            f"{acc_lo:.3f}..{acc_hi + half:.3f} s (TC from t1 = {t1:.3f} s to "
            f"t2 = {t2:.3f} s, lateral acceleration to t2 + {LOOKBACK} s, 1 s means)"
        )
    jerk_lo = t1 - LOOKBACK
    step = float(np.median(np.diff(t))) if dt is None else float(dt)
    if t[0] > jerk_lo - WINDOW:  # the steady motion before the run's first sample
        t = np.concatenate(([jerk_lo - WINDOW - step], t))
        acc, roll = (np.concatenate(([x[0]], x)) for x in (acc, roll))
    grid_acc = np.linspace(acc_lo, acc_hi, int(np.ceil((acc_hi - acc_lo) / step)) + 1)
    grid_jerk = np.linspace(jerk_lo, t2, max(2, int(np.ceil((t2 - jerk_lo) / step)) + 1))
    acc_1s = moving_mean(t, acc, grid_acc)
    jerk = (moving_mean(t, acc, grid_jerk + half) - moving_mean(t, acc, grid_jerk - half)) / WINDOW
    # the 1 s mean of the roll velocity is the roll angle's change over that second
    roll_1s = (np.interp(grid_jerk + half, t, roll) - np.interp(grid_jerk - half, t, roll)) / WINDOW
    return PCTPeaks(float(np.max(np.abs(acc_1s))), float(np.max(np.abs(jerk))),
                    float(np.max(np.abs(roll_1s))), float(t1), float(t2), float(jerk_lo))


def pct_peaks(timeseries: dict, route) -> PCTPeaks:
    """The peaks of P_CT of a run (a tcsim time series, see tcsim.simulate) on its route.

    Lateral acceleration: ``body_ay_felt``, the lateral specific force on an accelerometer fixed
    to the car body at its centre of mass (the floor-plane accelerometer of the standard, up to
    the roll acceleration times the height between them, which the 1 s means make negligible).
    Roll to the horizontal: ``body_roll`` (relative to the track plane, about the track's
    tangent) minus the cant angle phi(s) = asin(h(s) / s0) of the route at the body's position
    (the track plane rolls by -phi about the tangent; the route has no grade). t1, t2: the body's
    centre at ``route.tc_start`` and ``route.tc_end``.
    """
    t = np.asarray(timeseries["t"], dtype=float)
    s = np.asarray(timeseries["s"], dtype=float)
    if np.any(np.diff(s) <= 0):
        raise ValueError("timeseries['s'] must increase strictly (the body moves forward)")
    if s[0] > route.tc_start or s[-1] < route.tc_end:
        raise ValueError(f"the time series covers s = {s[0]:.3f}..{s[-1]:.3f} m, not the TC "
                         f"{route.tc_start:.3f}..{route.tc_end:.3f} m")
    roll = np.asarray(timeseries["body_roll"], dtype=float) - route.cant(s)
    t1, t2 = np.interp([route.tc_start, route.tc_end], s, t)
    return pct_peaks_of_signals(t, timeseries["body_ay_felt"], roll, t1, t2)


def pct(timeseries: dict, route, posture="standing") -> float:
    """P_CT [%] of a run for "standing" or "seated" passengers (EN 12299:2009, clause 7)."""
    if posture not in CONSTANTS:
        raise ValueError(f"posture must be one of {POSTURES}, got {posture!r}")
    return pct_peaks(timeseries, route).pct(posture)
