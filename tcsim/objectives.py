"""Quality functions of a run: QF1 (2.1), QF2 (2.2) and the body-acceleration integral (ACC).

All three are taken over the QF stretch ``route.qf_stretch = (s_a, s_b)``: the car body's centre
of mass from the TC's start to 100 m into the circular arc (the paper's L_C = s_b - s_a),
applied to the body's position ``timeseries["s"]`` [m].

    QF1 = integral |jerk| ds / L_C            [m/s^3]   (2.1)
    QF2 = max |jerk| on the stretch           [m/s^3]   (2.2)
    ACC = integral |lateral acceleration| ds / L_C   [m/s^2]  (the authors' earlier criterion)

The jerk is the column ``body_jy`` ("relative" measure: third time derivative of the body's
lateral coordinate in the canted track frame, docs/conventions.md), ``body_jy_plan`` ("plan":
the same coordinate measured horizontally, in a frame that does not turn with the cant) or
``body_jy_felt`` ("felt": derivative of the specific force on a body-fixed accelerometer), or
the time derivative of the matching acceleration column taken here when
``differentiation="gradient"``. The relative measure sees the track frame's roll: where the
ramp slope has a kink (the parabola's ends, any IDZ=1 curve with A_3 != 0) its jerk has spikes
that grow as the sampling period shrinks, so QF taken with it depends on the sampling there;
plan and felt measures converge. The default is therefore "felt", the jerk a passenger (or an
accelerometer on the car body) feels, which is also the quantity of the engineering criterion psi
(rate of change of unbalanced lateral acceleration). An optional zero-phase Butterworth low-pass is
applied to the series the criterion starts from (acceleration or jerk column). Every choice is
in :class:`ObjectiveSettings`, whose ``to_dict()`` is stored with each result.

Beside the paper's criteria (defaults unchanged): :data:`COMFORT_FILTERED`, the felt lateral
acceleration low-passed before it is differentiated; :func:`qf_stretch`, the stretch as the TC
plus N m of arc (N = 0: the TC alone; None: the paper's 100 m); and :data:`NAMED_CRITERIA`, the
criteria a study may name (QF1, QF2, ACC, PCT_standing, PCT_seated; P_CT in :mod:`tcsim.comfort`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import signal

from tcsim import comfort
from tcsim.config import Key, defaults, validate

CRITERIA = ("QF1", "QF2", "ACC")  # of quality_function
MEASURES = ("relative", "plan", "felt")
DIFFERENTIATIONS = ("column", "gradient")

# the keys of ObjectiveSettings (the study files' objective section): default, unit, range
OBJECTIVE_KEYS = {
    "measure": Key(MEASURES, "felt",
                   "relative (body_jy), plan (body_jy_plan) or felt (body_jy_felt)"),
    "differentiation": Key(DIFFERENTIATIONS, "column",
                           "column: stored jerk; gradient: d/dt of the acceleration"),
    "filter_cutoff_hz": Key(float, None, "zero-phase Butterworth low-pass cut-off; null: none",
                            "Hz", 0.01, 1e4, nullable=True),
    "filter_order": Key(int, 4, "Butterworth order (applied forward and backward)", "", 1, 10),
}
_DEFAULT = defaults(OBJECTIVE_KEYS)
# the criterion's stretch (a study's objective.beyond_tc; see qf_stretch)
BEYOND_TC = Key(float, None, "QF stretch: the TC and this much of the arc (0: the TC alone); "
                "null: the paper's TC + 100 m", "m", 0.0, 1e4, nullable=True)


@dataclass(frozen=True)
class ObjectiveSettings:
    """How the body's jerk (or acceleration) is obtained from a time series.

    measure : "relative" (body_ay, body_jy), "plan" (body_ay_plan, body_jy_plan) or "felt"
        (body_ay_felt, body_jy_felt).
    differentiation : "column" uses the stored jerk column; "gradient" differentiates the
        acceleration in time (second-order central differences, numpy.gradient).
    filter_cutoff_hz : cut-off of a zero-phase Butterworth low-pass [Hz]; None for no filter.
    filter_order : order of that filter (applied forward and backward, so the effective
        order is twice this).
    """

    measure: str = _DEFAULT["measure"]
    differentiation: str = _DEFAULT["differentiation"]
    filter_cutoff_hz: float | None = _DEFAULT["filter_cutoff_hz"]
    filter_order: int = _DEFAULT["filter_order"]

    def __post_init__(self):
        validate(self, OBJECTIVE_KEYS)

    def to_dict(self) -> dict:
        return asdict(self)


def _columns(settings: ObjectiveSettings):
    suffix = "" if settings.measure == "relative" else "_" + settings.measure
    return f"body_ay{suffix}", f"body_jy{suffix}"


def _lowpass(t: np.ndarray, x: np.ndarray, settings: ObjectiveSettings) -> np.ndarray:
    if settings.filter_cutoff_hz is None:
        return x
    dt = np.diff(t)
    fs = 1.0 / float(np.median(dt))
    if settings.filter_cutoff_hz >= 0.5 * fs:
        raise ValueError(
            f"filter_cutoff_hz = {settings.filter_cutoff_hz} Hz is not below the Nyquist "
            f"frequency {0.5 * fs:.4g} Hz of the time series"
        )
    sos = signal.butter(int(settings.filter_order), settings.filter_cutoff_hz, fs=fs, output="sos")
    return signal.sosfiltfilt(sos, x)


def signal_of(timeseries: dict, criterion: str = "QF1",
              settings: ObjectiveSettings = ObjectiveSettings()) -> np.ndarray:
    """The series a criterion integrates: body jerk [m/s^3] (QF1, QF2) or acceleration [m/s^2]
    (ACC), at the samples of ``timeseries["t"]``."""
    if criterion not in CRITERIA:
        raise ValueError(f"criterion must be one of {CRITERIA}, got {criterion!r}")
    acc_name, jerk_name = _columns(settings)
    t = np.asarray(timeseries["t"], dtype=float)
    if criterion == "ACC":
        return _lowpass(t, np.asarray(timeseries[acc_name], dtype=float), settings)
    if settings.differentiation == "column":
        return _lowpass(t, np.asarray(timeseries[jerk_name], dtype=float), settings)
    acc = _lowpass(t, np.asarray(timeseries[acc_name], dtype=float), settings)
    return np.gradient(acc, t, edge_order=2)


def _on_stretch(s: np.ndarray, x: np.ndarray, s_a: float, s_b: float):
    """Samples of x(s) on [s_a, s_b], with values interpolated at the two ends."""
    if s.size < 2 or np.any(np.diff(s) <= 0):
        raise ValueError("timeseries['s'] must increase strictly (the body moves forward)")
    if s[0] > s_a + 1e-9 or s[-1] < s_b - 1e-9:
        raise ValueError(
            f"the time series covers s = {s[0]:.3f}..{s[-1]:.3f} m, but the QF stretch is "
            f"{s_a:.3f}..{s_b:.3f} m"
        )
    inside = (s > s_a) & (s < s_b)
    s_w = np.concatenate([[s_a], s[inside], [s_b]])
    x_w = np.concatenate([[np.interp(s_a, s, x)], x[inside], [np.interp(s_b, s, x)]])
    return s_w, x_w


def quality_function(timeseries: dict, route, criterion: str = "QF1",
                     settings: ObjectiveSettings = ObjectiveSettings(), stretch=None) -> float:
    """QF1 [m/s^3], QF2 [m/s^3] or ACC [m/s^2] of a run over ``route.qf_stretch``, or over
    ``stretch = (s_a, s_b)`` [m] (e.g. the TC alone)."""
    x = np.abs(signal_of(timeseries, criterion, settings))
    s_a, s_b = route.qf_stretch if stretch is None else stretch
    s_w, x_w = _on_stretch(np.asarray(timeseries["s"], dtype=float), x, s_a, s_b)
    if not np.all(np.isfinite(x_w)):
        raise ValueError("the time series holds non-finite values on the QF stretch")
    if criterion == "QF2":
        return float(np.max(x_w))
    return float(np.trapezoid(x_w, s_w) / (s_b - s_a))


def qf_along_route(timeseries: dict, route, criterion: str = "QF1",
                   settings: ObjectiveSettings = ObjectiveSettings()):
    """The quality function as the body travels (the paper's Fig. 4b).

    Returns (s, QF(s)): 0 before the stretch's start s_a; after it, the integral from s_a to s
    divided by (s - s_a) for QF1 and ACC (so it decays like 1/(s - s_a) where the jerk has died
    out), the running maximum for QF2. At s = s_b it equals :func:`quality_function`.
    """
    x = np.abs(signal_of(timeseries, criterion, settings))
    s = np.asarray(timeseries["s"], dtype=float)
    s_a, _ = route.qf_stretch
    qf = np.zeros_like(s)
    after = s > s_a
    if not np.any(after):
        return s, qf
    s_w = np.concatenate([[s_a], s[after]])
    x_w = np.concatenate([[np.interp(s_a, s, x)], x[after]])
    if criterion == "QF2":
        qf[after] = np.maximum.accumulate(x_w)[1:]
    else:
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (x_w[1:] + x_w[:-1]) * np.diff(s_w))])
        qf[after] = integral[1:] / (s_w[1:] - s_a)
    return s, qf


#: QF1/QF2 of the jerk a passenger notices: the felt lateral acceleration low-passed at 0.5 Hz
#: (zero-phase Butterworth, order 4 each way) and then differentiated. 0.5 Hz is about the
#: bandwidth of P_CT's 1 s means (-3 dB at 0.44 Hz): it keeps the quasi-static jerk of a TC
#: (two to five seconds long) and drops the car body's hunting (about 2.4 Hz at 87 km/h,
#: docs/hunting.md), the part of QF1 that is noise to an optimizer. EN 12299's weighting W_d
#: is no choice here: its 0.4 Hz band-limiting high-pass removes that quasi-static jerk and
#: keeps the hunting.
COMFORT_FILTERED = ObjectiveSettings(measure="felt", differentiation="gradient",
                                     filter_cutoff_hz=0.5)


def qf_stretch(route, beyond_tc=None):
    """The QF stretch (s_a, s_b) [m] of the car body's centre: the TC and ``beyond_tc`` metres of
    the circular arc next to it (0: the TC alone); None gives ``route.qf_stretch``, the paper's
    TC + 100 m (at most the arc)."""
    if beyond_tc is None:
        return route.qf_stretch
    n = float(beyond_tc)
    if not 0.0 <= n <= route.arc_length:
        raise ValueError(f"beyond_tc must be 0..{route.arc_length:g} m (the arc's length), "
                         f"got {beyond_tc!r}")
    if route.reverse:
        return (route.tc_start - n, route.tc_end)
    return (route.tc_start, route.tc_end + n)


def _qf(criterion):
    def value(timeseries, route, settings=ObjectiveSettings(), beyond_tc=None):
        return quality_function(timeseries, route, criterion, settings,
                                stretch=qf_stretch(route, beyond_tc))
    value.__doc__ = (f"{criterion} [m/s^3; ACC m/s^2] of a run; settings: ObjectiveSettings (e.g. "
                     "COMFORT_FILTERED); beyond_tc: see qf_stretch.")
    return value


def _pct(posture):
    def value(timeseries, route):
        return comfort.pct(timeseries, route, posture)
    value.__doc__ = f"P_CT [%] of a run for {posture} passengers (EN 12299:2009, clause 7)."
    return value


#: criterion name -> function(timeseries, route, **options) -> number (a study names these)
NAMED_CRITERIA = {
    "QF1": _qf("QF1"),
    "QF2": _qf("QF2"),
    "ACC": _qf("ACC"),
    "PCT_standing": _pct("standing"),
    "PCT_seated": _pct("seated"),
}


def criterion_value(name: str, run, route, **options) -> float:
    """The named criterion of a run (a SimulationResult or its time series) on its route."""
    timeseries = getattr(run, "timeseries", run)
    if name not in NAMED_CRITERIA:
        raise ValueError(f"unknown criterion {name!r}; known: {', '.join(NAMED_CRITERIA)}")
    return float(NAMED_CRITERIA[name](timeseries, route, **options))


#: each named criterion's unit
CRITERION_UNITS = {"QF1": "m/s^3", "QF2": "m/s^3", "ACC": "m/s^2", "PCT_standing": "%",
                   "PCT_seated": "%"}


@dataclass(frozen=True)
class Criterion:
    """A study's objective: the named criterion, how its signal is obtained (settings, for
    QF1, QF2 and ACC), its stretch (beyond_tc; None: the paper's) and, with cases, how the
    cases' values combine (aggregate: mean or max; relative: each divided by the initial
    curve's). P_CT takes no options: its signals and interval are the standard's."""

    name: str = "QF1"
    settings: ObjectiveSettings = ObjectiveSettings()
    beyond_tc: float | None = None
    aggregate: str = "mean"
    relative: bool = False

    def __post_init__(self):
        if self.name not in NAMED_CRITERIA:
            raise ValueError(f"unknown criterion {self.name!r}; known: "
                             f"{', '.join(NAMED_CRITERIA)}")

    @property
    def takes_options(self) -> bool:
        """The criterion is a QF (or ACC): settings and beyond_tc apply."""
        return self.name in CRITERIA

    @property
    def options(self) -> dict:
        """Keyword options of :func:`criterion_value` for this criterion."""
        return {"settings": self.settings, "beyond_tc": self.beyond_tc} if self.takes_options else {}

    @property
    def posture(self) -> str:
        """The passengers' posture of P_CT's terms (standing unless PCT_seated)."""
        return "seated" if self.name == "PCT_seated" else "standing"

    def stretch(self, route) -> tuple:
        """The QF stretch (P_CT: the paper's, for the figures)."""
        return qf_stretch(route, self.beyond_tc if self.takes_options else None)

    def value(self, run, route) -> float:
        """The criterion of a run (a SimulationResult or its time series) on its route."""
        return criterion_value(self.name, run, route, **self.options)
