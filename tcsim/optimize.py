"""Moving penalty around scipy's Powell method (paper section 3.2), geometric conditions, and
replay of earlier evaluations from a journal.

The optimizer sees parameters in and a number out. For a point x:

- the geometric conditions give normalized violations c_i(x) (0 or less: satisfied) and
  V(x) = sum max(0, c_i)^2;
- if max c_i exceeds ``tolerance`` the point is rejected without a simulation:
  phi = geometry_penalty * Q0 * (1 + V) (the peaks of the paper's Fig. 4a; V keeps a slope
  back towards the admissible region), Q0 being the QF of the initial point x0 (1 when that
  run failed), so that a penalty stays above every QF whatever the criterion's size;
- otherwise it is simulated; a run that derails or fails gets phi = failure_penalty * Q0 *
  (1 + V) and its reason is kept; an ok run gets phi = QF * (1 + r_k V), with r_k the moving
  penalty weight of outer iteration k (r_0 = initial_weight, r_(k+1) = factor * r_k). The
  factor form keeps the weight free of the units and size of QF. Violations up to ROUNDING
  count as none, so the best point may break a condition by at most that.

Each outer iteration runs scipy.optimize.minimize(method="Powell") from the best point so far.
The loop stops after ``outer_iterations``, when an outer iteration improves the admissible best
QF by no more than Powell's relative ``ftol`` ("converged"), or when the budget of ``i_lim``
simulations is spent. Hard walls alone (tolerance 0) can trap Powell's line searches in a
corner of the admissible region; the band up to ``tolerance``, where the moving penalty acts,
smooths the walls. The best admissible point seen is returned (Powell's last point can be
worse).

Every evaluation is a record (dict). Records are keyed by the exact float values of x, so a run
that reads an earlier journal replays the deterministic Powell path from it without simulating
again; only points never seen cost a simulation (and count, with the replayed ones, against
i_lim).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.polynomial import polynomial as P
from scipy.optimize import minimize

from tcsim.config import Key, defaults, validate

STATUS_GEOMETRY = "geometry"
ROUNDING = 1e-4  # normalized violations up to this (0.01 % of 1/R or of a limit) count as met
# the keys of the study files' optimizer.powell section: scipy Powell's options, and the
# length of its initial directions
POWELL_KEYS = {
    "xtol": Key(float, 1e-4, "Powell xtol (line search, parameter units). 1e-4 is the "
                "paper's set-up of Table 2; a criterion's noise (tcsim noise) can make "
                "smaller steps meaningless: set xtol above its smallest resolvable step",
                "", 0.0, 1.0),
    "ftol": Key(float, 1e-4, "Powell ftol (relative). 1e-4 reproduces Table 2; QF1 of a "
                "hunting car is noisy at about 1e-3 of its value, so set ftol above the "
                "relative noise that tcsim noise measures (the design studies: 1e-3)",
                "-", 0.0, 1.0),
    "maxiter": Key(int, None, "Powell iterations per outer loop", "", 1, 100000,
                   nullable=True),
    "maxfev": Key(int, None, "Powell function calls per outer loop", "", 1, 1000000,
                  nullable=True),
    "initial_step": Key(float, 0.05, "initial direction length (coefficient units)", "",
                        1e-8, 10.0),
}
POWELL_OPTIONS = tuple(POWELL_KEYS)
_POWELL = defaults(POWELL_KEYS)


@dataclass(frozen=True)
class PowellSettings:
    """scipy Powell's options of one outer iteration (POWELL_KEYS): xtol [parameter units],
    ftol [-], maxiter and maxfev (None: scipy's), initial_step (the initial directions'
    length, parameter units)."""

    xtol: float = _POWELL["xtol"]
    ftol: float = _POWELL["ftol"]
    maxiter: int | None = _POWELL["maxiter"]
    maxfev: int | None = _POWELL["maxfev"]
    initial_step: float = _POWELL["initial_step"]

    def __post_init__(self):
        validate(self, POWELL_KEYS)

    def to_dict(self) -> dict:
        return asdict(self)


# the simulation budget (a study's optimizer.i_lim, tcsim.run's max_evals, --max-evals)
I_LIM_KEY = Key(int, 100, "maximum number of simulations (with cases: of evaluations, each one "
                "simulation per case)", "", 1, 100000)


# the keys of PenaltySettings (the study files' optimizer.penalty section)
PENALTY_KEYS = {
    "initial_weight": Key(float, 1000.0, "r_0", "-", 1e-12, 1e12),
    "factor": Key(float, 10.0, "r_(k+1) / r_k", "-", 1.0, 1e6),
    "outer_iterations": Key(int, 3, "outer loops (Powell runs)", "", 1, 100),
    "tolerance": Key(float, 0.02, "largest normalized violation still simulated", "-", 0.0, 10.0),
    "geometry_penalty": Key(float, 100.0, "QF of rejected geometry, as a multiple of the "
                            "initial curve's", "-", 1e-12, 1e12),
    "failure_penalty": Key(float, 100.0, "QF of a derailed or failed run, as a multiple of the "
                           "initial curve's", "-", 1e-12, 1e12),
}
_PENALTY = defaults(PENALTY_KEYS)


@dataclass(frozen=True)
class PenaltySettings:
    """Moving penalty schedule and penalty values.

    initial_weight, factor : r_0 and the factor between outer iterations [-].
    outer_iterations : maximum number of Powell runs.
    tolerance : largest normalized violation that is still simulated (then penalized by r_k);
        beyond it the geometry is rejected without a simulation [-].
    geometry_penalty, failure_penalty : phi of a rejected geometry and of a derailed or failed
        run, as multiples of the initial point's QF [-].
    """

    initial_weight: float = _PENALTY["initial_weight"]
    factor: float = _PENALTY["factor"]
    outer_iterations: int = _PENALTY["outer_iterations"]
    tolerance: float = _PENALTY["tolerance"]
    geometry_penalty: float = _PENALTY["geometry_penalty"]
    failure_penalty: float = _PENALTY["failure_penalty"]

    def __post_init__(self):
        validate(self, PENALTY_KEYS)


@dataclass
class OptimizationResult:
    x: np.ndarray            # best point seen (x0 when no simulation succeeded)
    record: dict | None      # its evaluation record; None: no simulation succeeded
    history: list            # records in the order this run asked for them (replays included)
    n_simulations: int       # simulations behind the result (journal included)
    n_new_simulations: int   # simulations done by this call
    stop_reason: str         # "converged", "outer_iterations" or "i_lim"
    outer_iterations: int
    weights: list = field(default_factory=list)

    @property
    def value(self) -> float | None:
        return None if self.record is None else self.record["QF"]


class _Budget(Exception):
    """The simulation budget i_lim is spent."""


def key_of(x) -> tuple:
    """Cache key of a point: its exact float values."""
    return tuple(float(v) for v in np.asarray(x, dtype=float).ravel())


def violation_measure(constraints: dict) -> tuple[float, float]:
    """(max c_i, V = sum max(0, c_i)^2) of normalized violations (0 for none; violations up
    to ROUNDING count as none)."""
    c = np.array(list(constraints.values()), dtype=float)
    if c.size == 0:
        return 0.0, 0.0
    positive = np.where(c > ROUNDING, c, 0.0)
    return float(positive.max()), float(np.sum(positive**2))


def penalized(record: dict, weight: float, settings: PenaltySettings, scale: float = 1.0) -> float:
    """phi of an evaluation record at penalty weight r_k; ``scale`` is Q0, the QF of the
    initial point."""
    V = record["violation"]
    if record["status"] == STATUS_GEOMETRY:
        return settings.geometry_penalty * scale * (1.0 + V)
    if record["status"] != "ok":
        return settings.failure_penalty * scale * (1.0 + V)
    return record["QF"] * (1.0 + weight * V)


def _best(records, weight, settings) -> dict | None:
    """Lowest phi among ok runs, admissible ones (V = 0) first."""
    ok = [r for r in records if r["status"] == "ok"]
    if not ok:
        return None
    return min(ok, key=lambda r: (r["violation"] > 0, penalized(r, weight, settings)))


def powell_options(options: dict, n: int, first_direction=None) -> dict:
    """scipy Powell options from the study's: initial_step [parameter units] sets the initial
    direction set to initial_step times an orthonormal basis, the identity, or, with
    ``first_direction``, a basis whose first vector points along it (the others complete it)."""
    unknown = set(options) - set(POWELL_OPTIONS)
    if unknown:
        raise ValueError(f"unknown Powell options {sorted(unknown)}; known: {POWELL_OPTIONS}")
    out = {k: v for k, v in options.items() if k != "initial_step" and v is not None}
    if options.get("initial_step") is not None:
        basis = np.eye(n)
        d = None if first_direction is None else np.asarray(first_direction, dtype=float).ravel()
        if d is not None and d.size == n and np.linalg.norm(d) > 0:
            q, _ = np.linalg.qr(np.column_stack([d, np.eye(n)]))
            basis = q.T.copy()  # rows; the first one along +-d
            if basis[0] @ d < 0:
                basis[0] = -basis[0]
        out["direc"] = float(options["initial_step"]) * basis
    return out


def minimize_with_penalty(simulate, x0, constraints=None, describe=None,
                          settings: PenaltySettings = PenaltySettings(), i_lim: int = 100,
                          powell: dict | None = None, journal=None, progress=None,
                          first_direction=None):
    """Moving-penalty Powell minimization of a simulated quality function.

    simulate(x) -> dict with "QF" (float or None), "status" ("ok", "derailed", "failed") and
        "reason"; may add fields (kept in the record) and "constraints", normalized violations
        of conditions on the run (> 0 broken), which join the geometric ones in V. Called only
        for admissible geometry.
    constraints(x) -> {name: c} normalized violations (> 0 broken); None for none.
    describe(x) -> dict of extra record fields (e.g. coefficients) for every evaluation.
    journal: object with ``records()`` (earlier records, each with "params") and
        ``append(record)``; None for no journal.
    progress(record, state): called after every evaluation; state holds n_simulations, i_lim,
        best (record or None), weight, source ("new", "journal": from an earlier run,
        "repeat": asked again in this run).
    first_direction: Powell's first search direction (parameter vector), e.g. towards another
        admissible point, where the start sits in a corner of the admissible set and every
        coordinate direction leaves it; None: coordinate directions.
    """
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.size == 0:
        raise ValueError("no free parameters to optimize")
    if int(i_lim) != i_lim or i_lim < 1:
        raise ValueError(f"i_lim must be an integer >= 1, got {i_lim!r}")
    options = powell_options(dict(powell or {}), x0.size, first_direction)
    cache = {}
    for rec in (journal.records() if journal is not None else []):
        cache[key_of(rec["params"])] = rec
    n_sim = sum(1 for r in cache.values() if r["simulated"])
    state = {"n_simulations": n_sim, "n_new": 0, "i_lim": int(i_lim), "best": None,
             "weight": settings.initial_weight, "scale": None}
    history = []

    seen = set()

    def evaluate(x) -> dict:
        key = key_of(x)
        rec = cache.get(key)
        source = "new" if rec is None else ("repeat" if key in seen else "journal")
        if rec is None:
            rec = _new_record(x, key)
        if state["scale"] is None:  # the first point asked for is x0: Q0
            state["scale"] = rec["QF"] if rec["status"] == "ok" and rec["QF"] > 0 else 1.0
        if source == "new":
            rec["weight"] = state["weight"]
            rec["phi"] = penalized(rec, state["weight"], settings, state["scale"])
            rec["penalty"] = rec["phi"] - (rec["QF"] or 0.0)
            cache[key] = rec
            if journal is not None:
                journal.append(rec)
        seen.add(key)
        history.append(rec)
        state["best"] = _best(history, state["weight"], settings)
        if progress is not None:
            progress(rec, dict(state, source=source))
        return rec

    def _new_record(x, key) -> dict:
        c = constraints(x) if constraints is not None else {}
        cmax, V = violation_measure(c)
        rec = {"i": len(cache) + 1, "params": list(key)}
        rec.update(describe(x) if describe is not None else {})
        rec.update({"violation": V, "constraints": c})
        if cmax > settings.tolerance:
            broken = ", ".join(f"{k} by {v:.3g}" for k, v in c.items() if v > ROUNDING)
            rec.update(QF=None, status=STATUS_GEOMETRY, reason=f"conditions broken: {broken}",
                       wall_time=0.0, simulated=False)
        else:
            if state["n_simulations"] >= state["i_lim"]:
                raise _Budget()
            start = time.perf_counter()
            out = dict(simulate(x))
            out.setdefault("wall_time", time.perf_counter() - start)
            run_conditions = out.pop("constraints", None) or {}
            rec.update(out)
            if run_conditions:             # conditions on the run (e.g. running safety)
                c = dict(c, **run_conditions)
                rec["constraints"] = c
                rec["violation"] = violation_measure(c)[1]
            rec.setdefault("reason", "")
            rec["simulated"] = True
            if rec["status"] == "ok" and not (rec.get("QF") is not None and np.isfinite(rec["QF"])):
                rec.update(status="failed", reason="quality function is not finite", QF=None)
            state["n_simulations"] += 1
            state["n_new"] += 1
        return rec

    def phi(x):
        return penalized(evaluate(x), state["weight"], settings, state["scale"])

    stop_reason, start, weights, k, previous = "outer_iterations", x0, [], 0, None
    outer_ftol = float(options.get("ftol", POWELL_KEYS["ftol"].default))
    try:
        for k in range(int(settings.outer_iterations)):
            state["weight"] = settings.initial_weight * settings.factor**k
            weights.append(state["weight"])
            minimize(phi, start, method="Powell", options=options)
            best = _best(history, state["weight"], settings)
            if best is None:
                break
            if k > 0 and best["violation"] == 0.0 and previous is not None and \
                    previous - best["QF"] <= outer_ftol * abs(previous):
                stop_reason = "converged"
                break
            previous = best["QF"] if best["violation"] == 0.0 else None
            start = np.array(best["params"])
        else:
            k = int(settings.outer_iterations) - 1
    except _Budget:
        stop_reason = "i_lim"
    best = _best(history, state["weight"], settings)
    return OptimizationResult(
        x=x0 if best is None else np.array(best["params"]), record=best, history=history,
        n_simulations=state["n_simulations"], n_new_simulations=state["n_new"],
        stop_reason=stop_reason, outer_iterations=k + 1, weights=weights,
    )


# -- geometric conditions of a transition curve (section 3.2) ---------------------------------

# the keys of Conditions (in the study files' conditions section)
CONDITION_KEYS = {
    "curvature_bounds": Key(bool, True, "curvature within [0, 1/R]"),
    "monotone_curvature": Key(bool, False, "curvature never decreasing"),
    "max_ramp_slope": Key(float, None, "largest ramp slope |dh/dl|", "-", 1e-5, 0.05,
                          nullable=True,
                          hint="the ramp slope is a ratio (1:400 = 0.0025), not per mille"),
}
_CONDITIONS = defaults(CONDITION_KEYS)


@dataclass(frozen=True)
class Conditions:
    """Conditions on a curve's shape, checked without a simulation.

    curvature_bounds : curvature within [0, 1/R] along the TC.
    monotone_curvature : curvature never decreasing along the TC.
    max_ramp_slope : largest |dh/dl| [-] (e.g. 1/400 = 0.0025), None for no limit.
    """

    curvature_bounds: bool = _CONDITIONS["curvature_bounds"]
    monotone_curvature: bool = _CONDITIONS["monotone_curvature"]
    max_ramp_slope: float | None = _CONDITIONS["max_ramp_slope"]

    def __post_init__(self):
        validate(self, CONDITION_KEYS)

    @classmethod
    def from_section(cls, section: dict) -> "Conditions":
        """The conditions of a study's conditions section (its other keys left)."""
        return cls(**{k: section[k] for k in CONDITION_KEYS})

    def to_dict(self) -> dict:
        return asdict(self)


def _extremes(poly: np.ndarray) -> tuple[float, float]:
    """Exact (min, max) of a polynomial (ascending coefficients) on [0, 1]."""
    u = [0.0, 1.0]
    if poly.size > 2:
        roots = P.polyroots(P.polyder(poly))
        u += [r.real for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and 0.0 < r.real < 1.0]
    values = P.polyval(np.array(u), poly)
    return float(values.min()), float(values.max())


def geometry_violations(curve, conditions: Conditions = Conditions()) -> dict:
    """Normalized violations {name: c} of a TransitionCurve (c <= 0: condition met), from the
    exact extremes of the normalized curvature g(u) = k R = h / H on u = l / l0 in [0, 1].

    curvature_min: max(-min g, -g'(0)); curvature_max: max(max g - 1, -g'(1)). With g(0) = 0
    and g(1) = 1, a curvature leaving [0, 1/R] at an end first shows as a wrong-signed end
    slope; the slope terms (relative to the parabola's g' = 1) measure that linearly, where
    min g alone would grow only with the square of the slope and give the moving penalty
    almost nothing to push with.
    monotone: -min g'; ramp_slope: max |i| / max_ramp_slope - 1 with i = H g' / l0.
    """
    g = np.zeros(curve.degree - 1)
    for j, a in curve.coefficients.items():
        g[j - 2] = j * (j - 1) * a
    dg = P.polyder(g)
    out = {}
    if conditions.curvature_bounds:
        g_min, g_max = _extremes(g)
        out["curvature_min"] = max(-g_min, -float(P.polyval(0.0, dg)))
        out["curvature_max"] = max(g_max - 1.0, -float(P.polyval(1.0, dg)))
    if conditions.monotone_curvature or conditions.max_ramp_slope is not None:
        d_min, d_max = _extremes(dg)
        if conditions.monotone_curvature:
            out["monotone"] = -d_min
        if conditions.max_ramp_slope is not None:
            i_max = curve.H / curve.l0 * max(abs(d_min), abs(d_max))
            out["ramp_slope"] = i_max / conditions.max_ramp_slope - 1.0
    return out
