"""Fleet studies: cases of several vehicles at their own speeds on one curve, each with its own
criterion or none and its own safety conditions (tcsim.study.cases, tcsim.study.fleet), with
the stand-in simulation of fakes.py; the studies that set none of it keep their fingerprints;
bad input (a vehicle above its service speed, a criterion a vehicle's run cannot give, the
Viennese bend's height a fleet leaves unset)."""

import csv
import json
import textwrap

import numpy as np
import pytest
from fakes import REPO, FakeSimulation, run_study, study_file, use_simulator

from tcsim.csvfile import read_units
from tcsim.study import fleet
from tcsim.study.cli import main
from tcsim.study.evaluator import Evaluator
from tcsim.study.folder import ResultFolder
from tcsim.study.schema import StudyError, load_study

ROUTE = "route: {run_out: 15.0}\n"  # the coach's leading wheelset runs 10.78 m ahead
FLEET = """
cases:
  - {name: coach100, vehicle: passenger_coach, speed_kmh: 100, criterion: QF1}
  - {name: coach120, vehicle: passenger_coach, speed_kmh: 120, criterion: QF1}
  - {name: freight60, speed_kmh: 60, criterion: none, safety: true}
  - {name: freight80, speed_kmh: 80, criterion: none, safety: true}
objective: {aggregate: mean}
"""


class SafetyFake(FakeSimulation):
    """FakeSimulation with EN 14363 indicators in its summary: the freight car's (the study's
    own vehicle, a stand-in without a name) Y/Q is 0.5 + v / 100 m/s, the coach's 5 (over
    its limit, but its cases ask for no safety)."""

    def __call__(self, route, vehicle, track, speed, settings=None, out_dir=None):
        result = super().__call__(route, vehicle, track, speed, settings, None)
        yq = 5.0 if getattr(vehicle, "name", "") == "passenger_coach" else 0.5 + speed / 100
        result.summary.update(YQ_max=yq, YQ_limit=0.8, sumY_max_kN=10.0, sumY_limit_kN=40.0,
                              dQ_Q_max=0.3, dQ_Q_limit=0.6)
        if out_dir is not None:
            result.save(out_dir)
        return result


def fleet_study(tmp_path, cases=FLEET, extra=""):
    return study_file(tmp_path, name="fleet.yaml", i_lim=4,
                      extra=ROUTE + textwrap.dedent(cases) + textwrap.dedent(extra))


def records(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_fleet_aggregates_its_criterion_cases_and_constrains_by_the_others(tmp_path,
                                                                            monkeypatch):
    sim = use_simulator(monkeypatch, SafetyFake())
    lines = []
    best = run_study(load_study(fleet_study(tmp_path)), progress=lines.append)
    out = tmp_path / "out"
    journal = [r for r in records(out / "evaluations.jsonl") if r["status"] == "ok"]
    assert journal
    for rec in journal:
        cases = rec["cases"]
        assert cases["freight60"] is None and cases["freight80"] is None
        assert rec["QF"] == pytest.approx(0.5 * (cases["coach100"] + cases["coach120"]))
    # the conditions are the freight car's safety only, its worst case (80 km/h: Y/Q 0.7222)
    by_case = {r["case"]: r for r in records(out / "cases.jsonl")}
    assert by_case["coach100"]["constraints"] is None
    assert by_case["freight80"]["constraints"]["YQ"] == pytest.approx((0.5 + 80 / 360) / 0.8 - 1)
    assert best["QF_cases"]["freight60"] is None and best["QF_cases"]["coach120"] > 0
    # the band: each vehicle at its own speeds and halfway between them
    with open(out / "band.csv") as fh:
        rows = list(csv.DictReader(fh))
    speeds = {v: sorted({round(float(r["speed_kmh"]), 9) for r in rows if r["vehicle"] == v})
              for v in ("passenger_coach", "freight_2axle")}
    assert speeds == {"passenger_coach": [100.0, 110.0, 120.0],
                      "freight_2axle": [60.0, 70.0, 80.0]}
    freight = [r for r in rows if r["vehicle"] == "freight_2axle" and r["curve"] == "initial"]
    assert all(r["criterion_name"] == "none" and r["criterion"] == "" for r in freight)
    assert float(freight[-1]["safety_ratio"]) == pytest.approx((0.5 + 80 / 360) / 0.8)
    for vehicle in ("passenger_coach", "freight_2axle"):
        assert (out / "figures" / f"criterion_speed_{vehicle}.png").exists()
    # band_units.csv: the coach's criterion (QF1) is the criterion column's; the band's runs
    # are one counted task (3 curves x 2 vehicles x 3 speeds; the cases' runs reused)
    units = read_units(out / "band.csv")
    assert units["criterion"] == "m/s^3" and units["sumY_max_kN"] == "kN"
    assert units["speed_kmh"] == "km/h" and list(units) == list(rows[0])
    band = [line for line in lines if "/18 simulations" in line]
    assert band and all(line.startswith("[fleet] ") for line in band)
    # the report's aggregates from band.csv are the study's own
    folder = ResultFolder(out)
    resolved = load_study(folder.resolved)
    vehicles = fleet.case_vehicles(resolved)
    assert vehicles == {"coach100": "passenger_coach", "coach120": "passenger_coach",
                        "freight60": "freight_2axle", "freight80": "freight_2axle"}
    rows = fleet.read_band(folder.band)
    agg = fleet.aggregates(rows, best, vehicles)
    assert agg["cases"]["best"] == pytest.approx(best["QF_best_run"], rel=1e-12)
    assert agg["cases"]["initial"] == pytest.approx(best["QF_initial"], rel=1e-12)
    assert agg["band"]["initial"] == pytest.approx(np.mean(
        [r["criterion"] for r in rows if r["curve"] == "initial" and r["criterion"] is not None]))
    row = fleet.summary(rows, best, vehicles, None)
    assert row["best_family"] in ("Bloss", "parabola (paper)") and "freight60=freight_2axle@60" \
        in row["cases"] and row["coefficients"].startswith("A5=")
    assert len(fleet.table(rows, best, vehicles)) == 2 + len(rows)
    # the families at the optimum's length, each vehicle at its speeds
    models = sorted(folder.models.iterdir())
    with Evaluator(resolved) as evaluator:
        same = fleet.same_length(evaluator, folder)
    assert {r["curve"] for r in same} == {f"{f}@l0" for f in fleet.CURVES[3:]}
    assert {r["l0"] for r in same} == {best["l0"]} and len(same) == 5 * 6
    assert (folder.same_length_runs / "freight_2axle" / "sine@l0" / "v70" / "run.json").exists()
    assert sorted(folder.models.iterdir()) == models  # the runs name the folder's own models/
    calls = sim.calls  # asked again: every run is read back, none simulated
    with Evaluator(resolved) as evaluator:
        assert fleet.same_length(evaluator, folder) == same
    assert sim.calls == calls


def test_studies_without_fleet_keys_keep_their_fingerprints(tmp_path):
    # as computed before fleet cases and vehicles' service sections existed
    for name, fingerprint in (("route01.yaml", "82c118b3d8ab9b65"),
                              ("coach.yaml", "75937f4183f6cf2b"),
                              ("design/route01_mixed.yaml", "d1311d201430c819")):
        assert load_study(REPO / "studies" / name).fingerprint() == fingerprint, name
    # a vehicle's service speed decides no run: changing it keeps a journal valid
    vehicle = (REPO / "vehicle_models" / "freight_2axle.yaml").read_text()
    (tmp_path / "car.yaml").write_text(vehicle.replace("max_speed_kmh: 135", "max_speed_kmh: 100"))
    assert "max_speed_kmh: 100" in (tmp_path / "car.yaml").read_text()
    path = study_file(tmp_path, extra="vehicle: car.yaml\n")
    assert load_study(path).fingerprint() == load_study(
        study_file(tmp_path, name="b.yaml")).fingerprint()
    # the fleet keys enter only the fingerprint of a study that sets them
    plain = load_study(fleet_study(tmp_path, FLEET.replace(", criterion: QF1", "")))
    assert "criterion" not in plain.cases[0].to_dict()
    assert load_study(fleet_study(tmp_path)).fingerprint() != plain.fingerprint()


@pytest.mark.parametrize("cases, key, message", [
    # the freight car is built for 135 km/h (vehicle_models/freight_2axle.yaml)
    ("cases: [{speed_kmh: 150}, {speed_kmh: 80}]", "cases[1]",
     "150 km/h is above the maximum service speed of the vehicle freight_2axle.yaml (135"),
    ("cases: [{vehicle: passenger_coach, speed_kmh: 210}]", "cases[1]",
     "of the vehicle passenger_coach.yaml (198 km/h"),
    ("cases: [{speed_kmh: 60, criterion: none}]", "cases", "every case's criterion is none"),
    ("cases: [{speed_kmh: 60, criterion: PCT_seated, objective: {filter_cutoff_hz: 2}}]",
     "cases[1].objective", "PCT_seated has none"),
    ("cases: [{speed_kmh: 60, criterion: QF3}]", "cases[1].criterion", "QF3"),
    ("cases: [{speed_kmh: 60, safety: maybe}]", "cases[1].safety", "maybe"),
    # a fleet whose vehicles' centres of gravity differ names the Viennese bend's
    ("cases: [{speed_kmh: 60}, {vehicle: passenger_coach, speed_kmh: 120}]\n"
     "band_curves: [viennese]", "route.viennese_cg_height_m",
     "missing: the Viennese bend is designed for one centre of gravity"),
])
def test_bad_fleet_input_is_exit_2(tmp_path, capsys, cases, key, message):
    path = fleet_study(tmp_path, cases + "\n")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: {key}:" in err and message in err, err


def test_a_route_speed_above_the_vehicles_is_refused(tmp_path, capsys):
    path = study_file(tmp_path, extra="route: {speed_kmh: 140, a_lim: 0.7}\n")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: route.speed_kmh: 140 km/h is above the maximum service speed" in err
    # compare --speed runs the study's vehicle at that speed
    assert main(["compare", str(study_file(tmp_path, name="b.yaml")), "--speed", "150"]) == 2
    assert "b.yaml: --speed 150: 150 km/h is above the maximum service speed" in \
        capsys.readouterr().err


def test_a_fleet_without_the_viennese_height_cannot_compare_the_bend(tmp_path, capsys):
    path = fleet_study(tmp_path)
    with pytest.raises(StudyError, match="route.viennese_cg_height_m: missing"):
        load_study(path).family("viennese")
    assert main(["compare", str(path), "--curve", "viennese", "--out",
                 str(tmp_path / "c.csv")]) == 2
    assert "route.viennese_cg_height_m: missing" in capsys.readouterr().err
    assert not (tmp_path / "c.csv").exists()
    given = fleet_study(tmp_path, extra="route: {run_out: 15.0, viennese_cg_height_m: 2.0}\n")
    assert load_study(given).family("viennese").cg_height == 2.0


def test_a_criterion_the_vehicles_run_cannot_give_is_refused_before_running(tmp_path, capsys,
                                                                           fake):
    # P_CT follows the car body 2.1 s past the TC (EN 12299): at 190 km/h 111 m, but the run
    # stops 2 m past the QF stretch (the TC and 100 m of arc)
    path = fleet_study(tmp_path, """
        route: {run_out: 15.0, arc_length: 120.0}
        cases: [{vehicle: passenger_coach, speed_kmh: 190, criterion: PCT_standing}]
        """)
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: cases[1].criterion: the vehicle passenger_coach cannot give " \
           "PCT_standing" in err and "set simulation.end_s" in err
    assert not (tmp_path / "out").exists() and fake.calls == 0
    # at 160 km/h the stretch suffices (94 m)
    ok = fleet_study(tmp_path, """
        route: {run_out: 15.0, arc_length: 120.0}
        cases: [{vehicle: passenger_coach, speed_kmh: 160, criterion: PCT_standing}]
        """)
    with Evaluator(load_study(ok)) as evaluator:
        evaluator.check_runs()
