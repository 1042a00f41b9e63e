"""Geometry of transition curves (the paper's polynomials and the families of practice) and
test routes (pure numpy, SI units)."""

from .curve import (
    MAX_DEGREE,
    MIN_DEGREE,
    ShapedCurve,
    TransitionCurve,
    coefficient_names,
    coefficient_power,
    curve_from_parameters,
    free_parameters,
    n_free_parameters,
    parabola,
    standard_curve,
)
from .families import FAMILIES, IFC_TYPES, FamilyCurve, family_curve, nearest_polynomial
from .lengths import F_LIM, PSI_LIM, length_multiplier, speed_kmh, transition_length
from .record import curve_from_record, curve_record, holds_curve
from .route import Route, TrackFrame
from .table2 import TABLE2, RouteCase

__all__ = [
    "MAX_DEGREE", "MIN_DEGREE", "ShapedCurve", "TransitionCurve", "curve_from_parameters",
    "coefficient_names", "coefficient_power",
    "free_parameters", "n_free_parameters", "parabola", "standard_curve", "F_LIM", "PSI_LIM", "length_multiplier",
    "speed_kmh", "transition_length", "Route", "TrackFrame", "TABLE2", "RouteCase",
    "FAMILIES", "IFC_TYPES", "FamilyCurve", "family_curve", "nearest_polynomial",
    "curve_record", "curve_from_record", "holds_curve",
]
