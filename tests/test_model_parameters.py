"""Parameter files: Table 1 of the paper in SI units, and clear errors for bad files."""

import math

import pytest
import yaml

from tcsim.model.parameters import builtin, load_track, load_vehicle


def test_vehicle_is_table_1_in_si_units():
    v = load_vehicle(builtin("vehicle", "freight_2axle"))
    assert v.body_mass == 30000 and v.wheelset_mass == 2400
    assert v.body_inertia == (17500, 185000, 185000)
    assert v.wheelset_inertia == (1700, 200, 1700)
    assert v.suspension_stiffness == (1.0e6, 0.8e6, 0.8e6)        # kN/m -> N/m
    assert v.suspension_damping == (60e3, 47e3, 42e3)             # kNs/m -> Ns/m
    assert v.semi_wheelbase == 3.16 and v.body_height == 1.04 and v.rolling_radius == 0.46
    assert v.shear_modulus == 82e9 and v.poisson_ratio == 0.28
    assert 0.3 <= v.friction <= 0.4 and v.contact_distance == 1.5
    assert math.isclose(v.static_wheel_load, (30000 + 2 * 2400) * 9.81 / 4)


def test_tracks():
    t = load_track(builtin("track", "flexible_discrete"))
    assert not t.rigid
    assert (t.vertical_mass, t.vertical_stiffness, t.vertical_damping) == (200, 70e6, 200e3)
    assert (t.lateral_mass, t.lateral_stiffness, t.lateral_damping) == (500, 25e6, 500e3)
    assert load_track(builtin("track", "rigid")).rigid


def _vehicle_dict():
    return yaml.safe_load(builtin("vehicle", "freight_2axle").read_text())


def _write(tmp_path, data):
    path = tmp_path / "car.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_unknown_key_names_file_and_key(tmp_path):
    data = _vehicle_dict()
    data["body"]["colour"] = "red"
    path = _write(tmp_path, data)
    with pytest.raises(ValueError, match=r"car\.yaml: body\.colour: unknown key"):
        load_vehicle(path)


def test_wrong_type_and_missing_key(tmp_path):
    data = _vehicle_dict()
    data["primary_suspension"]["stiffness_kN_per_m"]["lateral"] = "stiff"
    key = r"primary_suspension\.stiffness_kN_per_m\.lateral"
    with pytest.raises(ValueError, match=key + ": expected a number, got 'stiff'"):
        load_vehicle(_write(tmp_path, data))
    data = _vehicle_dict()
    del data["semi_wheelbase_m"]
    with pytest.raises(ValueError, match=r"semi_wheelbase_m: missing"):
        load_vehicle(_write(tmp_path, data))
    data = _vehicle_dict()
    data["contact"]["rail_inclination"] = 0.025
    with pytest.raises(ValueError, match=r"contact\.rail_inclination: 0.025 is not one of .*1:40"):
        load_vehicle(_write(tmp_path, data))


def test_track_errors(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text("name: x\ntype: rigid\nvertical: {mass_kg: 1}\n")
    with pytest.raises(ValueError, match="t.yaml: vertical: not allowed for a rigid track"):
        load_track(path)
    path.write_text("name: x\ntype: elastic\n")
    with pytest.raises(ValueError, match="t.yaml: type: 'elastic' is not one of rigid, flexible"):
        load_track(path)
    with pytest.raises(ValueError, match="no such track file"):
        load_track(tmp_path / "missing.yaml")


def test_a_variant_extends_the_base_file(tmp_path):
    base = load_vehicle(builtin("vehicle", "freight_2axle"))
    steep = load_vehicle(builtin("vehicle", "variants/rail_1in20"))
    assert steep.rail_inclination == "1:20" and base.rail_inclination == "1:40"
    same = {k: v for k, v in vars(steep).items() if k not in ("rail_inclination", "name", "source")}
    assert same == {k: v for k, v in vars(base).items() if k in same}
    assert steep.source.endswith(f"(extending {builtin('vehicle', 'freight_2axle')})")
    # a mapping is merged key by key, a value replaces; a missing base or a cycle is named
    (tmp_path / "a.yaml").write_text("extends: b.yaml\n")
    (tmp_path / "b.yaml").write_text("extends: a.yaml\n")
    with pytest.raises(ValueError, match=r"b\.yaml: extends: circular extends chain: "
                       r"\S*a\.yaml -> \S*b\.yaml -> \S*a\.yaml"):
        load_vehicle(tmp_path / "a.yaml")
    (tmp_path / "c.yaml").write_text("extends: nowhere.yaml\n")
    with pytest.raises(ValueError, match=r"c\.yaml: extends: no such vehicle file"):
        load_vehicle(tmp_path / "c.yaml")


def test_a_changed_base_changes_the_study_fingerprint(tmp_path):
    import hashlib

    from tcsim.study.schema import load_study
    from tcsim.study.study import _digest
    # files that extend nothing keep the plain sha256 of their bytes, a vehicle's service
    # section left out (older journals stay valid; test_study_fleet checks the fingerprints)
    for path in builtin("vehicle", "freight_2axle").parents[1].glob("*_models/*.yaml"):
        text = path.read_bytes()
        if path.parent.name == "vehicle_models":
            assert text.count(b"\nservice:\n") == 1 and text.rstrip().endswith(b"max_speed_kmh: "
                                                                         + text.split()[-1])
            text = text[:text.index(b"service:\n")]
        assert _digest(path, path.parent.name.split("_")[0]) == hashlib.sha256(text).hexdigest()
    data = _vehicle_dict()
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(data))
    (tmp_path / "car.yaml").write_text("extends: base.yaml\ncontact: {gauge_m: 1.44}\n")
    repo = builtin("vehicle", "freight_2axle").parents[1]
    study = tmp_path / "s.yaml"
    study.write_text(f"extends: {repo / 'studies' / 'route01.yaml'}\nvehicle: {tmp_path / 'car.yaml'}\n")
    before = load_study(study).fingerprint()
    data["contact"]["friction_coefficient"] = 0.2
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(data))
    assert load_study(study).fingerprint() != before


def test_the_coach_is_a_bogie_vehicle_in_si_units():
    v = load_vehicle(builtin("vehicle", "passenger_coach"))
    assert v.wheelsets == 4 and v.bogie.frame_mass == 2615.0
    assert v.wheelset_positions == pytest.approx((10.78, 8.22, -8.22, -10.78))
    assert v.semi_wheelbase == pytest.approx(10.78)            # to the outermost axles
    assert v.secondary.stiffness == (160e3, 160e3, 430e3)       # kN/m -> N/m
    assert v.secondary.anti_roll == 2.5e6 and v.secondary.bump_clearance == 0.025
    assert v.track_shift_alpha == 1.0


def test_topology_keys_are_checked(tmp_path):
    data = _vehicle_dict()
    data["secondary_suspension"] = {"lateral_spacing_m": 2.0}
    with pytest.raises(ValueError, match=r"secondary_suspension: not allowed without bogies"):
        load_vehicle(_write(tmp_path, data))
    coach = yaml.safe_load(builtin("vehicle", "passenger_coach").read_text())
    coach["semi_wheelbase_m"] = 1.28
    with pytest.raises(ValueError, match=r"semi_wheelbase_m: not allowed with bogies"):
        load_vehicle(_write(tmp_path, coach))
    coach = yaml.safe_load(builtin("vehicle", "passenger_coach").read_text())
    coach["bogies"]["pivot_semi_distance_m"] = 9500
    del coach["secondary_suspension"]["height_over_axle_m"]
    with pytest.raises(ValueError, match=r"pivot_semi_distance_m: 9500.0 is outside"
                       r"(.|\n)*secondary_suspension\.height_over_axle_m: missing"):
        load_vehicle(_write(tmp_path, coach))
