"""Speeds: m/s inside, km/h at the edges, one conversion (tcsim.units)."""

import re
from pathlib import Path

from tcsim import units
from tcsim.study.schema import load_study

TCSIM = Path(__file__).resolve().parents[1] / "tcsim"
STUDIES = TCSIM.parent / "studies"


def test_one_metre_per_second_is_three_point_six_km_h():
    # 1 km/h = 1000 m / 3600 s
    assert units.kmh(1.0) == 3.6 and units.ms(36.0) == 10.0
    assert units.ms(87.33) == 87.33 * 1000 / 3600


def test_no_bare_factor_of_3_6_outside_the_units_helper():
    bare = re.compile(r"(?<![\w.])3\.6(?![\d])")
    found = [f"{path.relative_to(TCSIM)}:{n}" for path in sorted(TCSIM.rglob("*.py"))
             if path.name != "units.py"
             for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
             if bare.search(line.split("#")[0])]
    assert not found, f"km/h <-> m/s by hand (use tcsim.units): {', '.join(found)}"


def test_a_route_speed_and_a_case_speed_of_the_same_km_h_are_the_same_m_s():
    # 130.21 km/h: 130.21 * (1 / 3.6) and 130.21 / 3.6 differ in the last bit; the route and
    # the case of one study must run at one speed
    study = load_study(STUDIES / "route02.yaml", cases=[{"speed_kmh": 130.21},
                                                         {"speed_kmh": 87.33}])
    assert study.route_data["speed_kmh"] == 130.21
    assert study.speed == study.cases[0].speed == units.ms(130.21)
    assert study.cases[0].speed_kmh == units.kmh(units.ms(130.21))


def test_a_speed_given_in_m_s_is_the_study_speed_unchanged():
    study = load_study(STUDIES / "route01.yaml", route={"speed": 24.258333, "speed_kmh": None})
    assert study.speed == 24.258333
    assert study.route_data["speed_kmh"] == units.kmh(24.258333)


def test_compare_speeds_are_shown_as_given(tmp_path, fake):
    """compare --speed: km/h at the edge, m/s inside, and the table shows the speed given
    (3.66 km/h / 3.6 * 3.6 is 3.6600000000000006: no conversion back)."""
    from fakes import study_file

    from tcsim.study.compare import compare
    study = load_study(study_file(tmp_path))
    rows = compare([study], ["initial"], speeds=[87.33, 3.66], progress=False)
    assert [r["speed_kmh"] for r in rows] == [87.33, 3.66]
    assert units.kmh(units.ms(3.66)) != 3.66  # what a round trip would have shown


def test_a_column_of_several_criteria_names_each_unit():
    from tcsim.study.criteria import criterion_unit
    assert criterion_unit(["QF1", "QF2", "QF1"]) == "m/s^3"
    assert criterion_unit(["QF1", "PCT_standing"]) == "PCT_standing %; QF1 m/s^3"
    assert criterion_unit(["relative QF1"]) == "-"   # a relative objective's: a ratio
    assert criterion_unit(["relative QF1", "QF2"]) == "QF2 m/s^3; relative QF1 -"
