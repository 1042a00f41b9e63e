"""A transition curve as the fields of a result file (run.json, best.json) and back."""

from __future__ import annotations

from .curve import TransitionCurve, coefficient_names
from .families import S0, FamilyCurve


def curve_record(curve) -> dict:
    """degree, R, H, l0, coefficients {"A5": A_5, ...} of a polynomial; of a family also family, its
    IFC type, cg_height and s0 (degree and coefficients None)."""
    fields = {"R": curve.R, "H": curve.H, "l0": curve.l0}
    if isinstance(curve, FamilyCurve):
        return dict(fields, degree=None, coefficients=None, family=curve.family,
                    ifc_type=curve.ifc_type, cg_height=curve.cg_height, s0=curve.s0)
    return dict(fields, degree=curve.degree,
                coefficients=coefficient_names(curve.coefficients))


def curve_from_record(record: dict):
    """The curve that :func:`curve_record` wrote (older files: polynomials, no family)."""
    if record.get("family"):
        return FamilyCurve(record["family"], record["R"], record["H"], record["l0"],
                           record.get("cg_height", 0.0), record.get("s0", S0))
    return TransitionCurve(record["degree"], record["R"], record["H"], record["l0"],
                           record["coefficients"])


def holds_curve(record: dict, curve) -> bool:
    """A result file's fields (run.json) are those of this curve (coefficients under any of
    their keys: older files name them "5")."""
    coefficients = record.get("coefficients")
    if isinstance(coefficients, dict):
        try:
            record = dict(record, coefficients=coefficient_names(coefficients))
        except (TypeError, ValueError):
            return False
    return all(record.get(k) == v for k, v in curve_record(curve).items())
