"""IFC 4.3 export and import (tcsim.ifc): IfcOpenShell's own geometry kernel and schema
validation judge the exported alignment; the import reads it back into the same route.

References no one here wrote: the curvature of the IFC 4.3 Bloss curve and Viennese bend
(IfcAlignmentHorizontalSegmentTypeEnum; ISO 16739-1:2024), IfcOpenShell's evaluation of the
file, its EXPRESS validation. Tolerances: issue 22 (1 mm, 1e-6 rad, 1e-7 1/m, 0.1 mm).
"""

import json
import sys

import numpy as np
import pytest

from tcsim.geometry import (
    FAMILIES,
    FamilyCurve,
    Route,
    TransitionCurve,
    family_curve,
    standard_curve,
)
from tcsim.ifc import families as F

NEEDS_IFC = "needs IfcOpenShell, the extra tcsim[ifc]: pip install -e \".[ifc]\""


def _curves():
    """Standard curves of odd degree and optimizer-like curves (near Bloss, as the optima of
    the paper's section 5) of every degree 3..11."""
    out = {f"standard{n}": standard_curve(n, 1200.0, 0.075, 48.73) for n in (3, 5, 7, 9, 11)}
    for n in (4, 6, 8, 10, 11):
        coefficients = {4: 0.05} if n == 4 else {n: 0.004, n - 1: -0.004, 5: -0.05, 4: 0.12}
        out[f"free{n}"] = TransitionCurve(n, 800.0, 0.1, 61.3, coefficients).normalized()
    return out


def _families():
    """Every family of practice on Route 1 (R = 1200 m, H = 75 mm, l0 = 48.73 m) and on a
    sharper, steeper curve; the Viennese bend with and without its gravity-centre term."""
    out = {family: family_curve(family, 1200.0, 0.075, 48.73) for family in FAMILIES}
    out.update({f"{family}_sharp": family_curve(family, 500.0, 0.15, 90.0, 2.5
                                                if family == "viennese" else None)
                for family in FAMILIES})
    out["viennese_hcg0"] = family_curve("viennese", 1200.0, 0.075, 48.73, 0.0)
    return out


CURVES = _curves()
CURVES["uncanted5"] = standard_curve(5, 3000.0, 0.0, 40.0)
FAMILY_CURVES = _families()
CURVES.update(FAMILY_CURVES)
# the geometry IFC 4.3's concept templates ('Curve Segment Geometry') give each family
FAMILY_GEOMETRY = {"clothoid": ["IfcClothoid"], "cosine": ["IfcCosineSpiral"],
                   "sine": ["IfcSineSpiral"], "bloss": ["IfcThirdOrderPolynomialSpiral"],
                   "helmert": ["IfcSecondOrderPolynomialSpiral"] * 2,
                   "viennese": ["IfcSeventhOrderPolynomialSpiral"]}
IFC_TYPES = {"clothoid": ("CLOTHOID", "LINEARTRANSITION"), "cosine": ("COSINECURVE",) * 2,
             "sine": ("SINECURVE",) * 2, "helmert": ("HELMERTCURVE",) * 2,
             "bloss": ("BLOSSCURVE",) * 2, "viennese": ("VIENNESEBEND",) * 2}


# -- the mapping onto IFC types (pure numpy) -------------------------------------------------

def test_standard_curves_are_the_ifc_types_bloss_and_viennese_bend():
    """IFC 4.3's BLOSSCURVE: k = (3u^2 - 2u^3) / R; VIENNESEBEND (gravity-centre height 0):
    k = (35u^4 - 84u^5 + 70u^6 - 20u^7) / R; CLOTHOID: k = u / R (u = l / l0)."""
    u = np.linspace(0.0, 1.0, 11)
    R = 900.0
    ifc = {3: u, 5: 3 * u**2 - 2 * u**3, 9: 35 * u**4 - 84 * u**5 + 70 * u**6 - 20 * u**7}
    for degree, name in ((3, "clothoid"), (5, "bloss"), (9, "viennese")):
        curve = standard_curve(degree, R, 0.1, 40.0)
        np.testing.assert_allclose(curve.curvature(40.0 * u) * R, ifc[degree], atol=1e-12)
        assert F.family_of(curve) == name
        assert F.mapping(curve) is F.FAMILIES[name]
    assert F.family_of(standard_curve(7, R, 0.1, 40.0)) is None


@pytest.mark.parametrize("power", [1, 2, 3, 5, 7])
def test_spiral_terms_give_the_curvature_back(power):
    """kappa(s) = sum sign(A_i) s^i / |A_i|^(i+1): terms and back, with the clothoid's shifted
    parameter."""
    rng = np.random.default_rng(power)
    b = rng.normal(size=power + 1) / 1000.0 ** (np.arange(power + 1) + 1)
    kind, terms, start = F.spiral_terms(b, power)
    assert kind == F.SPIRALS[F.spiral_power(power)]
    if power == 1:
        # the clothoid's curvature is t / (A |A|) at t = start + s
        A = terms["ClothoidConstant"]
        s = np.linspace(0.0, 50.0, 6)
        np.testing.assert_allclose((start + s) / (A * abs(A)), b[0] + b[1] * s, rtol=1e-12)
    np.testing.assert_allclose(F.spiral_coefficients(terms, start)[: power + 1], b, rtol=1e-12,
                               atol=1e-30)


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("family", ["cosine", "sine"])
def test_cosine_and_sine_spirals_carry_the_ifc_curvature(family, reverse):
    """IFC 4.3's COSINECURVE k R = (1 - cos(pi u)) / 2 and SINECURVE k R = u - sin(2 pi u) /
    (2 pi), from the IfcCosineSpiral / IfcSineSpiral terms (their heading's derivative)."""
    R, L = 900.0, 61.3
    s = np.linspace(0.0, L, 41)
    u = 1.0 - s / L if reverse else s / L
    ifc = {"cosine": 0.5 * (1 - np.cos(np.pi * u)),
           "sine": u - np.sin(2 * np.pi * u) / (2 * np.pi)}[family]
    kind, terms = F.trig_terms(family, 1.0 / R, L, reverse)
    np.testing.assert_allclose(F.trig_curvature(kind, terms, L, s) * R, ifc, atol=1e-14)


@pytest.mark.parametrize("reverse", [False, True])
def test_helmert_goes_over_two_second_order_pieces(reverse):
    """IFC 4.3's HELMERTCURVE: k R = 2 u^2 on the first half, 1 - 2 (1 - u)^2 on the second;
    each half one polynomial of power 2, exact."""
    curve = family_curve("helmert", 900.0, 0.1, 61.3)
    found = F.shape_pieces(curve, reverse)
    assert [(a, b) for a, b, _ in found] == [(0.0, 0.5), (0.5, 1.0)]
    for a, b, q in found:
        assert len(q) == 3
        sigma = a + np.linspace(0.0, 1.0, 11) * (b - a)
        u = 1.0 - sigma if reverse else sigma
        ifc = np.where(u <= 0.5, 2 * u**2, 1 - 2 * (1 - u) ** 2)
        np.testing.assert_allclose(np.polynomial.polynomial.polyval(
            np.linspace(0.0, 1.0, 11), q), ifc, atol=1e-15)


def test_degree_11_pieces_meet_the_tolerance_and_are_continuous():
    g = CURVES["standard11"]._g_poly()
    pieces, error = F.pieces(g)
    assert len(pieces) > 1 and error < F.PIECE_TOLERANCE
    for (_, _, q1), (_, _, q2) in zip(pieces[:-1], pieces[1:]):
        assert abs(np.sum(q1) - q2[0]) < 1e-14  # Lobatto points: the ends are exact
    sigma = np.linspace(0.0, 1.0, 1001)
    mine = np.concatenate([np.polynomial.polynomial.polyval((sigma[(sigma >= a) & (sigma < b)]
                                                             - a) / (b - a), q)
                           for a, b, q in pieces])
    assert np.max(np.abs(mine - np.polynomial.polynomial.polyval(sigma[:-1], g))) < 1e-10


# -- the file, as IfcOpenShell sees it ----------------------------------------------------------

ifcopenshell = pytest.importorskip("ifcopenshell", reason=NEEDS_IFC)
from tcsim.ifc import IfcError, kernel, reader, writer  # noqa: E402


def _export(tmp_path, curve, reverse=False, name="route"):
    route = Route(curve, 50.0, 100.0, 10.0, reverse=reverse, s0=1.5)
    path = tmp_path / f"{name}.ifc"
    writer.write(route, path, name)
    return route, path


@pytest.mark.parametrize("reverse", [False, True], ids=["ST-TC-CC", "CC-TC-ST"])
@pytest.mark.parametrize("name", list(CURVES))
def test_kernel_evaluation_matches_the_route(tmp_path, name, reverse):
    """At 1 m steps and every segment end: position 1 mm, heading 1e-6 rad, curvature
    1e-7 1/m, cant 0.1 mm."""
    route, path = _export(tmp_path, CURVES[name], reverse)
    model = ifcopenshell.open(str(path))  # kept: its entities live in it
    e = kernel.evaluate(model.by_type("IfcAlignment")[0])
    end = route.length - route.run_out
    assert e.ends[-1] == pytest.approx(end, abs=1e-9)
    for joint in (route.tc_start, route.tc_end):
        assert np.min(np.abs(e.s - joint)) < 1e-9
    frame = route.frame(e.s)
    assert np.max(np.linalg.norm(e.position - frame.position, axis=1)) < 1e-3
    assert np.max(np.abs(np.angle(np.exp(1j * (e.heading - route.heading(e.s)))))) < 1e-6
    assert np.max(np.abs(e.curvature - route.curvature(e.s))) < 1e-7
    assert np.max(np.abs(e.superelevation - route.superelevation(e.s))) < 1e-4
    # the checks can fail: the arc's curvature and its full cant are there to be matched
    mid_arc = route.tc_start / 2 if reverse else route.tc_end + route.arc_length / 2
    arc = kernel.evaluate(model.by_type("IfcAlignment")[0], s=[mid_arc])
    assert arc.curvature[0] == pytest.approx(1.0 / route.curve.R, rel=1e-6)
    assert arc.superelevation[0] == pytest.approx(route.curve.H, abs=1e-4)


def _validation_errors(model, express_rules=True):
    import ifcopenshell.validate
    logger = ifcopenshell.validate.json_logger()
    ifcopenshell.validate.validate(model, logger, express_rules=express_rules)
    return logger.statements


@pytest.mark.parametrize("name", ["standard9", "free11", *FAMILIES, "viennese_hcg0"])
def test_schema_validation_reports_no_error(tmp_path, name):
    """Attribute types, cardinalities, inverses and the EXPRESS WHERE rules."""
    _, path = _export(tmp_path, CURVES[name])
    model = ifcopenshell.open(str(path))
    assert _validation_errors(model) == []
    # and it does report a broken file: a curve segment without its parent curve
    model.by_type("IfcCurveSegment")[0].ParentCurve = None
    assert _validation_errors(model, express_rules=False)


def test_file_structure_an_ifc_viewer_expects(tmp_path):
    _, path = _export(tmp_path, CURVES["standard5"])
    model = ifcopenshell.open(str(path))
    assert model.schema_identifier == "IFC4X3_ADD2"
    (project,) = model.by_type("IfcProject")
    units = {u.UnitType: u.Name for u in project.UnitsInContext.Units}
    assert units["LENGTHUNIT"] == "METRE" and units["PLANEANGLEUNIT"] == "RADIAN"
    assert model.by_type("IfcSite") and model.by_type("IfcGeometricRepresentationSubContext")
    (alignment,) = model.by_type("IfcAlignment")
    layouts = [o.is_a() for rel in alignment.IsNestedBy for o in rel.RelatedObjects]
    assert layouts == ["IfcAlignmentHorizontal", "IfcAlignmentVertical", "IfcAlignmentCant"]
    kinds = [s.DesignParameters.PredefinedType
             for s in reader._nested(reader._nested(alignment, "IfcAlignmentHorizontal")[0],
                                     "IfcAlignmentSegment")]
    assert kinds == ["LINE", "BLOSSCURVE", "CIRCULARARC", "CIRCULARARC"]  # last: zero length
    spiral = [c.ParentCurve.is_a() for c in model.by_type("IfcCurveSegment")]
    assert "IfcThirdOrderPolynomialSpiral" in spiral
    # the same route gives the same file but for the header's time stamp
    (tmp_path / "again").mkdir()
    _, again = _export(tmp_path / "again", CURVES["standard5"])
    body = [[line for line in p.read_text().splitlines() if not line.startswith("FILE_NAME")]
            for p in (path, again)]
    assert body[0] == body[1] and len(body[0]) > 100


# -- import -----------------------------------------------------------------------------------

@pytest.mark.parametrize("reverse", [False, True], ids=["ST-TC-CC", "CC-TC-ST"])
@pytest.mark.parametrize("name", list(CURVES))
def test_round_trip_gives_the_same_route(tmp_path, name, reverse):
    """A polynomial comes back as its coefficients, a family as that family (its R, H, l0
    and the Viennese bend's h_cg), each within 1e-9 relative."""
    route, path = _export(tmp_path, CURVES[name], reverse)
    d = reader.read(path, "route", 1)
    assert d["warnings"] == [] and d["reverse"] is reverse
    curve = reader.curve_of(d)
    back = Route(curve, d["straight_length"], d["arc_length"], route.run_out, d["reverse"])
    c0 = route.curve
    assert type(curve) is type(c0)
    for a, b in ((curve.R, c0.R), (curve.H, c0.H), (curve.l0, c0.l0),
                 (back.straight_length, route.straight_length),
                 (back.arc_length, route.arc_length)):
        assert a == pytest.approx(b, rel=1e-9)
    if isinstance(c0, FamilyCurve):
        assert curve.family == c0.family
        assert curve.cg_height == pytest.approx(c0.cg_height, rel=1e-9, abs=0.0)
    else:
        scale = max(abs(a) for a in c0.coefficients.values())
        for j, a in c0.coefficients.items():
            assert abs(curve.coefficients.get(j, 0.0) - a) <= 1e-9 * scale
    s = np.linspace(0.0, route.length, 501)
    np.testing.assert_allclose(back.curvature(s), route.curvature(s), rtol=0,
                               atol=1e-9 / c0.R)
    np.testing.assert_allclose(back.superelevation(s), route.superelevation(s), rtol=0,
                               atol=1e-9 * max(c0.H, 1e-3))
    np.testing.assert_allclose(back.plan_position(s), route.plan_position(s), rtol=0, atol=1e-9)


@pytest.mark.parametrize("reverse", [False, True], ids=["ST-TC-CC", "CC-TC-ST"])
@pytest.mark.parametrize("name", list(FAMILY_CURVES))
def test_each_family_goes_over_its_own_ifc_types(tmp_path, name, reverse):
    """Business logic: the family's horizontal and cant PredefinedType (IFC 4.3's enums), the
    Viennese bend's GravityCenterLineHeight; geometry: its own spiral(s), in plan and cant."""
    curve = CURVES[name]
    _, path = _export(tmp_path, curve, reverse)
    model = ifcopenshell.open(str(path))
    (horizontal,) = [s for s in model.by_type("IfcAlignmentHorizontalSegment")
                     if s.PredefinedType not in ("LINE", "CIRCULARARC")]
    (cant,) = [s for s in model.by_type("IfcAlignmentCantSegment")
               if s.PredefinedType != "CONSTANTCANT"]
    assert (horizontal.PredefinedType, cant.PredefinedType) == IFC_TYPES[curve.family]
    assert cant.HorizontalLength == pytest.approx(curve.l0) == horizontal.SegmentLength
    assert horizontal.GravityCenterLineHeight == (curve.cg_height or None)
    plan, reference = kernel.curves(model.by_type("IfcAlignment")[0])
    for composite in (plan, reference):
        spirals = [s.ParentCurve.is_a() for s in composite.Segments
                   if not s.ParentCurve.is_a("IfcLine") and not s.ParentCurve.is_a("IfcCircle")]
        assert spirals == FAMILY_GEOMETRY[curve.family]
    assert not model.by_type("IfcPropertySet")  # the business logic carries a family


def test_a_family_type_over_another_curve_is_read_by_its_type_with_a_warning(tmp_path):
    """The business logic decides, and the reader says the geometry disagrees."""
    _, path = _export(tmp_path, CURVES["sine"])
    model = ifcopenshell.open(str(path))
    for segment in model.by_type("IfcAlignmentHorizontalSegment"):
        if segment.PredefinedType == "SINECURVE":
            segment.PredefinedType = "COSINECURVE"
    model.write(str(path))
    d = reader.read(path)
    assert d["family"] == "cosine"
    assert d["warnings"] == [f"{path}: alignment 'route': horizontal segment 2 'transition' "
                             "(COSINECURVE): its IfcCurveSegments are not the cosine curve of "
                             "its type: read as the cosine curve"]


def test_viennese_bend_keeps_its_shift_with_another_rail_head_distance(tmp_path):
    """IFC's term reads the cant angle with the file's RailHeadDistance (the route's s0): the
    height written keeps h_cg H / s0, and the import gives the curve back."""
    curve = family_curve("viennese", 1200.0, 0.075, 48.73, 1.5)
    route = Route(curve, 50.0, 100.0, 0.0, s0=1.6)
    writer.write(route, tmp_path / "v.ifc")
    model = ifcopenshell.open(str(tmp_path / "v.ifc"))
    (segment,) = [s for s in model.by_type("IfcAlignmentHorizontalSegment")
                  if s.PredefinedType == "VIENNESEBEND"]
    assert segment.GravityCenterLineHeight == pytest.approx(1.6)
    assert model.by_type("IfcAlignmentCant")[0].RailHeadDistance == pytest.approx(1.6)
    back = reader.curve_of(reader.read(tmp_path / "v.ifc"))
    assert back.shift_coefficient == pytest.approx(curve.shift_coefficient, rel=1e-12)
    assert back.cg_height == pytest.approx(1.5, rel=1e-12)


@pytest.mark.parametrize("name", ["standard5", "free8", "free10"])
def test_import_from_the_geometry_alone(tmp_path, name):
    """Without tcsim's property set (a file from another tool): the spirals give the curve."""
    route, path = _export(tmp_path, CURVES[name])
    model = ifcopenshell.open(str(path))
    for rel in model.by_type("IfcRelDefinesByProperties"):
        model.remove(rel)
    model.write(str(path))
    d = reader.read(path)
    c0 = route.curve
    tolerance = 1e-12 if name != "free10" else 1e-8  # 10: a fit through its 7th-order pieces
    curve = reader.curve_of(d)
    # Bloss's type and its own spiral: the family; another polynomial on its spiral: itself
    assert d["family"] == ("bloss" if name == "standard5" else None)
    u = np.linspace(0.0, 1.0, 101)
    assert np.max(np.abs(curve.g(u) - c0.g(u))) < tolerance
    assert np.max(np.abs(curve.curvature_shape(u) - c0.curvature_shape(u))) < tolerance


def test_import_errors_name_the_file_and_segment(tmp_path):
    _, path = _export(tmp_path, CURVES["standard5"])
    with pytest.raises(IfcError, match=r"route\.ifc.*no transition 2"):
        reader.read(path, transition=2)
    with pytest.raises(IfcError, match="no alignment named 'x'"):
        reader.read(path, alignment="x")
    model = ifcopenshell.open(str(path))
    for segment in model.by_type("IfcAlignmentHorizontalSegment"):
        if segment.PredefinedType == "BLOSSCURVE":
            segment.PredefinedType = "CUBIC"
    model.write(str(path))
    with pytest.raises(IfcError, match=r"route\.ifc: alignment 'route': horizontal segment 2 "
                                       r"'transition' \(CUBIC\): unsupported"):
        reader.read(path)
    empty = tmp_path / "empty.ifc"
    model = ifcopenshell.file(schema="IFC4X3_ADD2")
    model.create_entity("IfcProject", GlobalId=ifcopenshell.guid.new(), Name="p")
    model.write(str(empty))
    with pytest.raises(IfcError, match=r"empty\.ifc: no IfcAlignment"):
        reader.read(empty)
    junk = tmp_path / "junk.ifc"
    junk.write_text("not ifc")
    with pytest.raises(IfcError, match="junk.ifc: not a readable IFC file"):
        reader.read(junk)


# -- the study and the command line ------------------------------------------------------------

def _study_file(tmp_path, text):
    path = tmp_path / "imported.yaml"
    path.write_text("extends: smoke\n" + text)
    return path


def test_study_route_from_ifc_and_cli_export(tmp_path, capsys):
    """export a study's curve, then a study whose route is that file: the same route."""
    from tcsim import load_study
    from tcsim.study.cli import main
    target = tmp_path / "r1.ifc"
    curve = "mine:A5=-0.05;A4=0.12;A3=0.0933333"
    assert main(["export", "smoke", "--curve", curve, "--ifc", str(target)]) == 0
    assert "r1.ifc: alignment 'smoke mine'" in capsys.readouterr().out
    original = load_study("smoke")
    from tcsim.study.compare import parse_curve
    exported = original.route(parse_curve(curve, original)[1])
    study = load_study(_study_file(tmp_path, "route: {ifc: r1.ifc, transition: 1}\n"))
    imported = study.route(study.initial)
    assert study.l0 == pytest.approx(original.l0, rel=1e-9)
    s = np.linspace(0.0, exported.length, 301)
    np.testing.assert_allclose(imported.curvature(s), exported.curvature(s), atol=1e-12)
    np.testing.assert_allclose(imported.superelevation(s), exported.superelevation(s),
                               atol=1e-12)
    assert main(["validate", str(tmp_path / "imported.yaml")]) == 0
    assert "r1.ifc: transition 1, a polynomial" in capsys.readouterr().out


@pytest.mark.parametrize("family", FAMILIES)
def test_cli_export_of_every_family_drives_a_study(tmp_path, capsys, family):
    """`tcsim export smoke --curve <family>`: the family at its own length over its own IFC
    type; a study whose route is that file starts from the same family curve."""
    from tcsim import load_study
    from tcsim.study.cli import main
    assert main(["export", "smoke", "--curve", family, "--ifc", str(tmp_path / "f.ifc")]) == 0
    assert f"{family} ({IFC_TYPES[family][0]}) transition" in capsys.readouterr().out
    exported = load_study("smoke").family(family)
    study = load_study(_study_file(tmp_path, "route: {ifc: f.ifc}\n"))
    initial = study.initial
    assert isinstance(initial, FamilyCurve) and initial.family == family
    for a, b in ((initial.R, exported.R), (initial.H, exported.H), (initial.l0, exported.l0),
                 (initial.cg_height, exported.cg_height)):
        assert a == pytest.approx(b, rel=1e-9, abs=0.0)
    assert isinstance(study.start, TransitionCurve)  # the optimizer's polynomial nearest it
    assert main(["validate", str(tmp_path / "imported.yaml")]) == 0
    assert f"f.ifc: transition 1, the {family} family" in capsys.readouterr().out


def test_cli_export_from_a_result_folder(tmp_path, capsys):
    """A result folder: its resolved.yaml and best.json (as the runner writes them)."""
    from tcsim import load_study
    from tcsim.study.cli import main
    from tcsim.study.folder import coefficients_json
    study = load_study("smoke", output=tmp_path / "result")
    folder = tmp_path / "result"
    folder.mkdir()
    (folder / "resolved.yaml").write_text(study.resolved_yaml())
    best = study.initial.with_coefficients({5: -0.04, 4: 0.1}).normalized()
    (folder / "best.json").write_text(json.dumps(
        {"degree": 5, "R": best.R, "H": best.H, "l0": best.l0,
         "coefficients": coefficients_json(best)}))
    target = tmp_path / "best.ifc"
    assert main(["export", str(folder), "--curve", "best", "--ifc", str(target)]) == 0
    d = reader.read(target)
    assert d["coefficients"][5] == pytest.approx(best.coefficients[5], rel=1e-12)


@pytest.mark.parametrize("args, message", [
    (["smoke", "--ifc", "{tmp}/nowhere/x.ifc"], "no folder"),
    (["smoke", "--ifc", "{tmp}/x.txt"], "ending in .ifc"),
    (["{tmp}", "--ifc", "{tmp}/x.ifc"], "not a result folder"),
    (["smoke", "--curve", "A9=1", "--ifc", "{tmp}/x.ifc"], "A_9 is outside|A9"),
    (["smoke", "--curve", "best", "--ifc", "{tmp}/x.ifc"], "best.json"),
    (["smoke", "--curve", "VIENNESEBEND", "--ifc", "{tmp}/x.ifc"], "VIENNESEBEND is viennese"),
    (["smoke", "--curve", "cosine", "--ifc", "{tmp}/x.txt"], "ending in .ifc"),
])
def test_cli_export_bad_input_exits_2(tmp_path, capsys, args, message, monkeypatch):
    from tcsim.study.cli import main
    monkeypatch.chdir(tmp_path)
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    assert main(["export", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and any(m in err for m in message.split("|"))
    assert not list(tmp_path.glob("*.ifc"))


def test_study_with_a_bad_ifc_file_exits_2(tmp_path, capsys):
    from tcsim.study.cli import main
    study = _study_file(tmp_path, "route: {ifc: missing.ifc}\n")
    assert main(["validate", str(study)]) == 2
    err = capsys.readouterr().err
    assert "imported.yaml: route.ifc:" in err and "missing.ifc: no such file" in err


def test_without_ifcopenshell_the_command_says_how_to_install(tmp_path, capsys, monkeypatch):
    from tcsim.study.cli import main
    monkeypatch.setitem(sys.modules, "ifcopenshell", None)  # import fails
    assert main(["export", "smoke", "--ifc", str(tmp_path / "x.ifc")]) == 2
    assert 'pip install -e ".[ifc]"' in capsys.readouterr().err
    assert not (tmp_path / "x.ifc").exists()


def test_import_refuses_a_compound_curve_and_mirrors_a_right_hand_one(tmp_path):
    route, path = _export(tmp_path, CURVES["standard5"])
    model = ifcopenshell.open(str(path))
    segments = {s.PredefinedType: s for s in model.by_type("IfcAlignmentHorizontalSegment")
                if s.SegmentLength > 0}
    for segment in segments.values():  # the same curve turning right, read from its spiral
        for key in ("StartRadiusOfCurvature", "EndRadiusOfCurvature"):
            setattr(segment, key, -getattr(segment, key))
    for spiral in model.by_type("IfcThirdOrderPolynomialSpiral"):
        for key in ("CubicTerm", "QuadraticTerm"):
            setattr(spiral, key, -getattr(spiral, key))
    for rel in model.by_type("IfcRelDefinesByProperties"):
        model.remove(rel)
    model.write(str(tmp_path / "right.ifc"))
    d = reader.read(tmp_path / "right.ifc")
    assert d["R"] == pytest.approx(route.curve.R) and "turns right" in d["warnings"][0]
    # the mirrored spiral is Bloss's own (no warning that the geometry is another curve)
    assert d["family"] == "bloss" and len(d["warnings"]) == 1
    u = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(reader.curve_of(d).g(u), route.curve.g(u), atol=1e-12)
    segments["LINE"].PredefinedType = "CIRCULARARC"  # now an arc before the transition
    segments["LINE"].StartRadiusOfCurvature = segments["LINE"].EndRadiusOfCurvature = -3000.0
    model.write(str(tmp_path / "compound.ifc"))
    with pytest.raises(IfcError, match="compound.ifc: .*BLOSSCURVE.*lies between CIRCULARARC "
                                       "and CIRCULARARC"):
        reader.read(tmp_path / "compound.ifc")


@pytest.mark.parametrize("family, height", [(f, None) for f in FAMILIES] + [("viennese", 1.5)])
def test_import_of_an_alignment_written_by_ifcopenshell(tmp_path, family, height):
    """A file tcsim did not write: IfcOpenShell's alignment API lays out LINE + transition +
    CIRCULARARC from the business logic alone (its own mapping of each type, the Viennese
    bend's gravity-centre term included, to IfcCurveSegments); the import reads the family
    of the type, and the route of that family is the one IfcOpenShell's kernel evaluates."""
    import ifcopenshell.api
    import ifcopenshell.api.alignment as api
    kind, cant_kind = IFC_TYPES[family]
    model = ifcopenshell.file(schema="IFC4X3_ADD2")
    project = ifcopenshell.api.run("root.create_entity", model, ifc_class="IfcProject", name="p")
    project.UnitsInContext = model.createIfcUnitAssignment([
        model.createIfcSIUnit(UnitType=t, Name=n)
        for t, n in (("LENGTHUNIT", "METRE"), ("PLANEANGLEUNIT", "RADIAN"))])
    ifcopenshell.api.run("context.add_context", model, context_type="Model")
    alignment = api.create(model, "line", include_vertical=True, include_cant=True)
    horizontal, cant = api.get_horizontal_layout(alignment), api.get_cant_layout(alignment)
    cant.RailHeadDistance = 1.5
    R, l0, H = 900.0, 55.0, 0.09
    # the cant first: IfcOpenShell maps a Viennese bend with the cant segment beside it
    for kind_i, start, length, h0, h1 in (("CONSTANTCANT", 0.0, 40.0, 0.0, 0.0),
                                          (cant_kind, 40.0, l0, 0.0, H),
                                          ("CONSTANTCANT", 40.0 + l0, 80.0, H, H)):
        api.create_layout_segment(model, cant, model.createIfcAlignmentCantSegment(
            StartDistAlong=start, HorizontalLength=length, StartCantLeft=0.0, EndCantLeft=0.0,
            StartCantRight=h0, EndCantRight=h1, PredefinedType=kind_i))
    end = np.eye(4)
    for kind_i, r0, r1, length in (("LINE", 0.0, 0.0, 40.0), (kind, 0.0, R, l0),
                                   ("CIRCULARARC", R, R, 80.0)):
        end = api.create_layout_segment(model, horizontal, model.createIfcAlignmentHorizontalSegment(
            StartPoint=model.createIfcCartesianPoint((float(end[0, 3]), float(end[1, 3]))),
            StartDirection=float(np.arctan2(end[1, 0], end[0, 0])), StartRadiusOfCurvature=r0,
            EndRadiusOfCurvature=r1, SegmentLength=length, PredefinedType=kind_i,
            GravityCenterLineHeight=height if kind_i == kind else None))
    api.create_layout_segment(model, api.get_vertical_layout(alignment),
                              model.createIfcAlignmentVerticalSegment(
                                  StartDistAlong=0.0, HorizontalLength=120.0 + l0, StartHeight=0.0,
                                  StartGradient=0.0, EndGradient=0.0,
                                  PredefinedType="CONSTANTGRADIENT"))
    path = tmp_path / "api.ifc"
    model.write(str(path))
    d = reader.read(path)
    assert (d["R"], d["cant"], d["l0"], d["straight_length"], d["arc_length"]) == \
        pytest.approx((R, H, l0, 40.0, 80.0))
    assert (d["family"], d["cg_height"], d["warnings"]) == (family, height or 0.0, [])
    route = Route(reader.curve_of(d), d["straight_length"], d["arc_length"], 0.0)
    e = kernel.evaluate(model.by_type("IfcAlignment")[0])
    assert np.max(np.linalg.norm(e.position[:, :2] - route.plan_position(e.s), axis=1)) < 1e-3
    assert np.max(np.abs(e.heading - route.heading(e.s))) < 1e-6
    assert np.max(np.abs(e.superelevation - route.superelevation(e.s))) < 1e-4
    # IfcOpenShell 0.9.0 starts Helmert's second half inside its spiral (SegmentStart > 0);
    # its kernel's heading then jumps by 2.8e-8 rad at the half, where the central difference
    # makes a spike of 1.4e-4 1/m (tcsim's own files start each half at 0: tested above)
    away = np.abs(e.s - (40.0 + 0.5 * l0)) > 1e-3 if family == "helmert" else slice(None)
    assert np.max(np.abs(e.curvature - route.curvature(e.s))[away]) < 1e-7


@pytest.mark.parametrize("straight, arc", [(0.0, 100.0), (50.0, 0.0)])
def test_round_trip_without_a_straight_or_an_arc(tmp_path, straight, arc):
    route = Route(CURVES["standard7"], straight, arc, 0.0)
    writer.write(route, tmp_path / "r.ifc")
    d = reader.read(tmp_path / "r.ifc")
    assert (d["straight_length"], d["arc_length"], d["R"], d["l0"]) == \
        pytest.approx((straight, arc, route.curve.R, route.curve.l0), rel=1e-12)


def test_done_when_a_result_folder_exports_and_its_file_drives_a_study(tmp_path, monkeypatch,
                                                                        capsys):
    """Issue 22's check with the runner's own result folder (a fake simulator in place of
    Exudyn): run, export the best curve, run a study whose route is that file."""
    from fakes import FakeSimulation, use_simulator

    from tcsim import load_study
    from tcsim.study import runner
    from tcsim.study.cli import main
    from tcsim.study.folder import curve_of, read_json
    monkeypatch.setattr(runner.plots, "figures", lambda *args: {})
    use_simulator(monkeypatch, FakeSimulation())
    monkeypatch.chdir(tmp_path)
    assert main(["run", "smoke", "--out", "output/route01", "--max-evals", "3"]) == 0
    assert main(["export", "output/route01", "--curve", "best", "--ifc", "r1.ifc"]) == 0
    best = curve_of(read_json(tmp_path / "output/route01/best.json"))
    study_file = _study_file(tmp_path, "route: {ifc: r1.ifc, alignment: smoke best}\n"
                             "optimizer: {i_lim: 2}\n")
    study = load_study(study_file)
    for j, a in best.coefficients.items():
        assert study.initial.coefficients[j] == pytest.approx(a, rel=1e-9, abs=1e-15)
    assert main(["run", str(study_file), "--out", "output/imported"]) == 0
    assert (tmp_path / "output/imported/best.json").exists()
