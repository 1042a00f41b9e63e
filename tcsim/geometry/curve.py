"""Polynomial transition curves of the paper, formulas (3.1)-(3.4).

A curve of degree n (3..11) is given by its coefficients A_j, j = 3..n:

    y(l) = 1/R  * sum_j A_j l^j / l0^(j-2)                        (3.1)
    k(l) = 1/R  * g(l/l0),   h(l) = H g(l/l0),   i(l) = H g'(l/l0) / l0   (3.2)-(3.4)

with the normalized curvature g(u) = sum_j j (j-1) A_j u^(j-2), u = l / l0 in [0, 1]. The
coordinate l is taken as arc length (docs/conventions.md), so k is also the heading's derivative.

Condition IDZ=1 (normalization): g(1) = 1, i.e. k(l0) = 1/R and h(l0) = H.
Condition IDZ=2 (tangency): also i(0) = i(l0) = 0, i.e. A_3 = 0 and g'(1) = 0.

Coefficient keys: a TransitionCurve holds A_j by the power j (an int); every result (best.json,
run.json, summary.json, the journal, StudyResult.coefficients, the history's columns, ``--curve
A5=...``) names it as the paper does, "A5" (:func:`coefficient_names`, highest power first).
A curve takes either key, and "5" of files written before 2026-12-16 (:func:`coefficient_power`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from math import factorial

import numpy as np
from numpy.polynomial import polynomial as P

MIN_DEGREE = 3
MAX_DEGREE = 11


def coefficient_power(key) -> int:
    """The power j of a coefficient's key: j, its name "A5" (or "a5"), or "5" (older files);
    raises ValueError for another key."""
    text = key[1:] if isinstance(key, str) and key[:1] in ("A", "a") else key
    try:
        j = int(text)
    except (TypeError, ValueError):
        raise ValueError(f"a coefficient's key is A<j> (e.g. A5) or the power j, got {key!r}") from None
    if isinstance(key, float) and key != j:
        raise ValueError(f"a coefficient's power is an integer, got {key!r}")
    return j


def coefficient_names(coefficients: dict) -> dict:
    """{"A5": A_5, "A4": A_4, ...}: coefficients by any key (:func:`coefficient_power`) under
    their names, highest power first, as floats."""
    powers = {coefficient_power(k): float(a) for k, a in coefficients.items()}
    return {f"A{j}": powers[j] for j in sorted(powers, reverse=True)}


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _check_degree(degree) -> int:
    if isinstance(degree, bool) or int(degree) != degree:
        raise ValueError(f"degree must be an integer, got {degree!r}")
    degree = int(degree)
    if not MIN_DEGREE <= degree <= MAX_DEGREE:
        raise ValueError(f"degree must be within {MIN_DEGREE}..{MAX_DEGREE}, got {degree}")
    return degree


class ShapedCurve:
    """A transition curve as the route needs it, by its normalized shapes of u = l / l0.

    A subclass defines R [m], H [m], l0 [m], ``g(u, derivative=0)`` = h / H (the cant shape;
    the route takes derivatives up to the 3rd), ``curvature_shape(u, derivative=0)`` = k R
    of the track axis (up to the 2nd) and ``heading_integral(u)``, the integral of the
    curvature shape from 0 (heading = l0 / R times it); all vectorized. From them come the
    curvature, cant and ramp slope along the TC, vectorized over l [m]."""

    def curvature(self, l):
        """Curvature k(l) [1/m]; the paper's (3.2), k = y''(l), for its polynomials."""
        return self.curvature_shape(np.asarray(l, dtype=float) / self.l0) / self.R

    def superelevation(self, l):
        """Superelevation (cant) h(l) [m]; the paper's (3.3)."""
        return self.H * self.g(np.asarray(l, dtype=float) / self.l0)

    def ramp_slope(self, l):
        """Inclination of the superelevation ramp i(l) = dh/dl [-]; the paper's (3.4)."""
        return self.H / self.l0 * self.g(np.asarray(l, dtype=float) / self.l0, 1)

    @property
    def end_value(self) -> float:
        """g(1): 1 for a normalized curve (IDZ=1; every family)."""
        return float(self.g(1.0))


@dataclass(frozen=True)
class TransitionCurve(ShapedCurve):
    """A polynomial transition curve, formulas (3.1)-(3.4), in SI units.

    Parameters
    ----------
    degree : int
        Polynomial degree n, 3..11.
    R : float
        Radius of the circular arc at the curve's end [m].
    H : float
        Superelevation (cant) at the curve's end [m]; 0 for an uncanted curve.
    l0 : float
        Length of the transition curve [m].
    coefficients : dict
        A_j by j (3 <= j <= degree); missing ones are 0. Taken as given: use
        :meth:`normalized` for IDZ=1.
    """

    degree: int
    R: float
    H: float
    l0: float
    coefficients: dict = field(default_factory=dict)

    def __post_init__(self):
        degree = _check_degree(self.degree)
        object.__setattr__(self, "degree", degree)
        object.__setattr__(self, "R", _check_positive("R", self.R))
        object.__setattr__(self, "l0", _check_positive("l0", self.l0))
        H = float(self.H)
        if not np.isfinite(H) or H < 0.0:
            raise ValueError(f"H must be a finite superelevation >= 0 m, got {self.H!r}")
        if H > 0.2:
            raise ValueError(
                f"H = {H} m is not a superelevation in metres (more than 200 mm); "
                "was it given in millimetres?"
            )
        object.__setattr__(self, "H", H)
        coefficients = {}
        for key, a in dict(self.coefficients).items():
            j = coefficient_power(key)
            if not MIN_DEGREE <= j <= degree:
                raise ValueError(
                    f"coefficient index A_{j} is outside 3..{degree} for a curve of degree {degree}"
                )
            a = float(a)
            if not np.isfinite(a):
                raise ValueError(f"coefficient A_{j} is not finite: {a!r}")
            coefficients[j] = a
        object.__setattr__(
            self, "coefficients", {j: coefficients.get(j, 0.0) for j in range(degree, 2, -1)}
        )

    # -- the normalized curvature g(u) and its polynomial coefficients in u --
    def _g_poly(self) -> np.ndarray:
        """Coefficients of g(u) = k R = h / H in ascending powers of u."""
        c = np.zeros(self.degree - 1)
        for j, a in self.coefficients.items():
            c[j - 2] = j * (j - 1) * a
        return c

    def g(self, u, derivative: int = 0):
        """Normalized curvature g(u) = k R (or its derivative in u), u = l / l0."""
        return P.polyval(np.asarray(u, dtype=float), P.polyder(self._g_poly(), derivative))

    def curvature_shape(self, u, derivative: int = 0):
        """k R (or its derivative in u): g itself, the paper's curvature and cant share it."""
        return self.g(u, derivative)

    def heading_integral(self, u):
        """G1(u) = integral of g from 0 to u = sum_j j A_j u^(j-1); heading = l0 / R * G1."""
        return P.polyval(np.asarray(u, dtype=float), P.polyint(self._g_poly()))

    # -- formulas (3.1)-(3.4), vectorized over l [m] --
    def y(self, l):
        """Lateral coordinate y(l) [m], formula (3.1)."""
        u = np.asarray(l, dtype=float) / self.l0
        return self.l0**2 / self.R * P.polyval(u, P.polyint(self._g_poly(), 2))

    # -- conditions (curvature, superelevation, ramp_slope, end_value: ShapedCurve) --
    def normalized(self) -> "TransitionCurve":
        """The curve with coefficients scaled so that k(l0) = 1/R and h(l0) = H (IDZ=1)."""
        g1 = self.end_value
        if abs(g1) < 1e-12:
            raise ValueError("cannot normalize: the curvature vanishes at l0 for these coefficients")
        return self.with_coefficients({j: a / g1 for j, a in self.coefficients.items()})

    def with_coefficients(self, coefficients: dict) -> "TransitionCurve":
        return TransitionCurve(self.degree, self.R, self.H, self.l0, coefficients)

    @property
    def length_multiplier(self) -> float:
        """m of (4.4)-(4.5): the maximum normalized ramp slope max |g'(u)| on [0, 1].

        i_max = m H / l0; 1 for the parabola, 1.5 for Bloss, 1.875, 2.1875, 2.4609 for the
        standard curves of degree 7, 9, 11.
        """
        d1 = P.polyder(self._g_poly())
        candidates = [0.0, 1.0]
        if len(d1) > 1:
            roots = P.polyroots(P.polyder(d1))
            candidates += [r.real for r in np.atleast_1d(roots) if abs(r.imag) < 1e-9 and 0 < r.real < 1]
        return float(np.max(np.abs(P.polyval(np.array(candidates), d1))))

    def formula(self, digits: int = 7) -> str:
        """The curve written as in the paper's (5.1)."""
        body = ""
        for j, a in self.coefficients.items():
            if a != 0.0:
                sign = ("-" if a < 0 else "") if not body else (" - " if a < 0 else " + ")
                body += f"{sign}{abs(a):.{digits}g} * l^{j} / {self.l0:g}^{j - 2}"
        return f"y = 1/{self.R:g} * ({body or '0'})"


def standard_curve(degree: int, R: float, H: float, l0: float) -> TransitionCurve:
    """The standard transition curve of an odd degree (Zboinski's [12]).

    Its normalized curvature g has a ramp slope g'(u) proportional to u^N (1-u)^N with
    N = (degree - 3) / 2: curvature with N vanishing derivatives at both ends, ramp slope
    symmetric about l0/2. Degree 3 is the parabola, 5 Bloss (4.1), 7 (4.2), 9 (4.3).
    Even degrees have two standard curves each; they are not built here.
    """
    degree = _check_degree(degree)
    if degree % 2 == 0:
        raise ValueError(
            f"standard curves are defined here for odd degrees 3..11 only; degree {degree} "
            "(even) has two standard curves: give its coefficients explicitly"
        )
    N = (degree - 3) // 2
    scale = Fraction(factorial(2 * N + 1), factorial(N) ** 2)  # 1 / B(N+1, N+1): g(1) = 1
    # g'(u) = scale * u^N (1-u)^N = scale * sum_k C(N,k) (-1)^k u^(N+k); integrate once for g,
    # then A_j = [u^(j-2)] g / (j (j-1)).
    coefficients = {}
    for k in range(N + 1):
        power = N + k + 1  # power of u in g
        gk = scale * Fraction(factorial(N), factorial(k) * factorial(N - k)) * (-1) ** k / power
        j = power + 2
        coefficients[j] = float(gk / (j * (j - 1)))
    return TransitionCurve(degree, R, H, l0, coefficients)


def parabola(R: float, H: float, l0: float) -> TransitionCurve:
    """The 3rd-degree parabola y = l^3 / (6 R l0): linear curvature and ramp."""
    return standard_curve(3, R, H, l0)


# -- the optimizer's free parameters ------------------------------------------------------------

def n_free_parameters(degree: int, idz: int) -> int:
    """Number of free parameters: n - 3 for IDZ=1, n - 5 for IDZ=2."""
    degree = _check_degree(degree)
    if idz == 1:
        return degree - 3
    if idz == 2:
        if degree < 5:
            raise ValueError(f"IDZ=2 (tangency at both ends) needs degree >= 5, got {degree}")
        return degree - 5
    raise ValueError(f"idz must be 1 (normalization) or 2 (normalization and tangency), got {idz!r}")


def curve_from_parameters(params, degree: int, R: float, H: float, l0: float, idz: int = 1) -> TransitionCurve:
    """Coefficients from the free parameters [A_n, A_(n-1), ...] under condition idz.

    IDZ=1: the free parameters are A_n..A_4; A_3 follows from g(1) = 1.
    IDZ=2: the free parameters are A_n..A_6, A_3 = 0; A_5, A_4 follow from g(1) = 1, g'(1) = 0.
    """
    n_free = n_free_parameters(degree, idz)
    params = np.asarray(params, dtype=float).ravel()
    if params.size != n_free:
        raise ValueError(
            f"a curve of degree {degree} under IDZ={idz} has {n_free} free parameters "
            f"(A_{degree}..), got {params.size}"
        )
    if not np.all(np.isfinite(params)):
        raise ValueError(f"free parameters must be finite, got {params.tolist()}")
    coefficients = {degree - k: float(p) for k, p in enumerate(params)}
    if idz == 1:
        rest = sum(j * (j - 1) * a for j, a in coefficients.items())
        coefficients[3] = (1.0 - rest) / 6.0
    else:
        g1 = sum(j * (j - 1) * a for j, a in coefficients.items())
        d1 = sum(j * (j - 1) * (j - 2) * a for j, a in coefficients.items())
        # 20 A5 + 12 A4 = 1 - g1 ;  60 A5 + 24 A4 = -d1
        a5, a4 = np.linalg.solve([[20.0, 12.0], [60.0, 24.0]], [1.0 - g1, -d1])
        coefficients.update({5: float(a5), 4: float(a4), 3: 0.0})
    return TransitionCurve(degree, R, H, l0, coefficients)


def free_parameters(curve: TransitionCurve, idz: int = 1) -> np.ndarray:
    """The free parameters [A_n, A_(n-1), ...] of a curve under condition idz (inverse of
    :func:`curve_from_parameters` for a curve that satisfies the condition)."""
    if not isinstance(curve, TransitionCurve):
        raise ValueError(f"the {getattr(curve, 'family', type(curve).__name__)} curve is not a "
                         "polynomial: it has no free parameters (nearest_polynomial gives the "
                         "polynomial nearest it)")
    n_free = n_free_parameters(curve.degree, idz)
    return np.array([curve.coefficients[curve.degree - k] for k in range(n_free)], dtype=float)
