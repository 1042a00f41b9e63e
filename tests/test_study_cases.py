"""Multi-case (robust) objectives: a curve judged at several speeds, with the cheap stand-in
simulation of fakes.py (its body acceleration is v^2 k low-passed, so each speed
gives its own value): aggregation, the case journal and its resume, workers, bad input."""

import csv
import json
import multiprocessing
import re
import textwrap

import numpy as np
import pytest
from fakes import FakeSimulation, run_study, study_file, use_simulator

from tcsim.study.cases import aggregate
from tcsim.study.cli import main
from tcsim.study.schema import StudyError, load_study

CASES = """
cases:
  - {speed_kmh: 80}
  - {speed_kmh: 95, weight: 3}
"""


def case_study(tmp_path, cases=CASES, objective="", i_lim=6, name="cases.yaml"):
    return study_file(tmp_path, name=name, i_lim=i_lim,
                      extra=textwrap.dedent(cases) + textwrap.dedent(objective))


def records(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_aggregates_are_the_weighted_mean_and_the_maximum():
    assert aggregate([1.0, 2.0], [1.0, 3.0], "mean") == pytest.approx(1.75)
    assert aggregate([1.0, 2.0, 0.5], [1.0, 0.0, 1.0], "max") == 2.0
    with pytest.raises(ValueError, match="aggregate"):
        aggregate([1.0], [1.0], "median")


def test_each_evaluation_is_the_aggregate_of_its_cases(tmp_path, fake):
    best = run_study(load_study(case_study(tmp_path)), progress=lambda line: None)
    out = tmp_path / "out"
    journal = records(out / "evaluations.jsonl")
    cases = records(out / "cases.jsonl")
    assert len(journal) >= 2
    for rec in journal:
        if rec["status"] != "ok":
            continue
        v80, v95 = rec["cases"]["v80"], rec["cases"]["v95"]
        assert rec["QF"] == pytest.approx((v80 + 3 * v95) / 4, rel=1e-12)
        assert v95 > v80  # more speed, more jerk: the stand-in's a = v^2 k
    simulated = [r for r in journal if r["simulated"] and "reused" not in r]
    # every case of every simulated evaluation is in the case journal, once
    assert len(cases) == 2 * len(simulated)
    assert len({(tuple(r["params"]), r["case"]) for r in cases}) == len(cases)
    # the reference runs: one folder per case, the aggregate's run.json above them
    initial = json.loads((out / "runs" / "initial" / "run.json").read_text())
    assert set(initial["cases"]) == {"v80", "v95"}
    v95 = json.loads((out / "runs" / "initial" / "v95" / "run.json").read_text())
    assert v95["speed"] == pytest.approx(95 / 3.6) and initial["reference_case"] == "v80"
    assert best["QF_initial"] == pytest.approx(
        (initial["cases"]["v80"]["QF"] + 3 * initial["cases"]["v95"]["QF"]) / 4)
    assert best["QF"] <= best["QF_initial"]
    assert set(best["QF_cases"]) == {"v80", "v95"}
    # the band: initial, parabola and optimum at the cases' speeds and between them
    band = (out / "band.csv").read_text().splitlines()
    speeds = sorted({float(line.split(",")[2]) for line in band[1:]})
    assert speeds == pytest.approx([80.0, 87.5, 95.0])
    assert len(band) == 1 + 3 * 3 and (out / "figures" / "criterion_speed.png").exists()
    units = dict(line.split(",") for line in (out / "band_units.csv").read_text().splitlines())
    assert list(units) == ["column"] + band[0].split(",")   # every column, in its order
    assert units["criterion"] == "m/s^3" and units["speed_kmh"] == "km/h" and units["l0"] == "m"
    assert units["PCT_standing"] == "%" and units["curve"] == ""


def test_an_interrupted_evaluation_resumes_case_by_case(tmp_path, monkeypatch):
    class Interrupting(FakeSimulation):
        def __call__(self, *args, **kwargs):
            if self.calls == self.stop_at:
                raise KeyboardInterrupt()
            return super().__call__(*args, **kwargs)

    sim = use_simulator(monkeypatch, Interrupting())
    # initial (2 cases) + parabola (2) + the first new evaluation's first case, then stop
    sim.stop_at = 5
    path = case_study(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        run_study(load_study(path), progress=lambda line: None)
    out = tmp_path / "out"
    assert len(records(out / "cases.jsonl")) == 1
    assert not (out / "best.json").exists()
    first = records(out / "cases.jsonl")[0]

    resumed = use_simulator(monkeypatch, FakeSimulation())
    best = run_study(load_study(path), progress=lambda line: None)
    # the finished case is not simulated again: its line is the one kept
    cases = records(out / "cases.jsonl")
    assert cases[0] == first
    assert sum(1 for r in cases if r["params"] == first["params"]) == 2
    journal = records(out / "evaluations.jsonl")
    new = sum(1 for r in journal if r["simulated"] and "reused" not in r)
    # after the resume: the evaluations' cases but the one finished before, the optimum's two
    # runs (none when the start is best) and the band's speed between the cases, per curve
    optimum = 0 if best["best_evaluation"] == 1 else 2
    assert resumed.calls == 2 * new - 1 + optimum + 3

    use_simulator(monkeypatch, FakeSimulation())
    (tmp_path / "again").mkdir()
    reference = run_study(load_study(case_study(tmp_path / "again")),
                                 progress=lambda line: None)
    assert best["QF"] == reference["QF"] and best["coefficients"] == reference["coefficients"]


def test_relative_max_is_1_for_the_initial_curve_and_below_where_every_case_improves(
        tmp_path, fake):
    best = run_study(load_study(case_study(
        tmp_path, objective="objective: {aggregate: max, relative: true}\n")),
        progress=lambda line: None)
    assert best["QF_initial"] == 1.0
    ratios = [best["QF_cases"][c] / best["QF_cases_initial"][c] for c in ("v80", "v95")]
    assert best["QF"] == pytest.approx(max(ratios), rel=1e-12)


@pytest.mark.skipif(multiprocessing.get_start_method() != "fork",
                    reason="the stand-in simulation reaches worker processes by fork")
def test_cases_side_by_side_in_worker_processes_give_the_same_numbers(tmp_path, monkeypatch):
    use_simulator(monkeypatch, FakeSimulation())
    serial = run_study(load_study(case_study(tmp_path, i_lim=3)),
                              progress=lambda line: None)
    parallel_dir = tmp_path / "parallel"
    parallel_dir.mkdir()
    parallel = run_study(load_study(case_study(parallel_dir, i_lim=3)),
                                progress=lambda line: None, workers=2)
    for key in ("QF", "QF_initial", "QF_parabola", "coefficients", "QF_cases"):
        assert parallel[key] == serial[key], key


def test_a_classic_study_keeps_its_fingerprint_and_cases_change_it(tmp_path):
    plain = load_study(study_file(tmp_path))
    spelled = load_study(study_file(tmp_path, name="b.yaml", extra=textwrap.dedent("""
        objective: {aggregate: mean, relative: false, beyond_tc: null}
        """)))
    assert plain.fingerprint() == spelled.fingerprint()  # journals of earlier versions stay valid
    assert load_study(case_study(tmp_path)).fingerprint() != plain.fingerprint()


@pytest.mark.parametrize("cases, key, reason", [
    ("cases: []", "cases", "non-empty list"),
    ("cases: [{speed_kmh: 80, weight: -1}]", "cases[1].weight", "outside the plausible range"),
    ("cases: [{speed_kmh: 800}]", "cases[1].speed_kmh", "outside the plausible range"),
    ("cases: [{speed_kmh: 80, a_lim: 0.3}]", "cases[1]", "exactly one"),
    ("cases: [{speed: 80}]", "cases[1].speed", "did you mean speed_kmh"),
    ("cases: [{speed_kmh: 80, vehicle: nowhere.yaml}]", "cases[1].vehicle", "no such file"),
    ("cases: [{speed_kmh: 80}, {speed_kmh: 80}]", "cases[2].name", "two cases named"),
    ("cases: [{speed_kmh: 80, weight: 0}]", "cases", "every weight is 0"),
    ("objective: {criterion: PCT}", "objective.criterion", "not one of"),
    ("objective: {aggregate: median}", "objective.aggregate", "not one of"),
])
def test_bad_cases_name_the_file_and_the_key_before_any_simulation(tmp_path, fake, capsys,
                                                                   cases, key, reason):
    path = case_study(tmp_path, cases=cases + "\n")
    with pytest.raises(StudyError) as err:
        load_study(path)
    assert any(f == str(path) and k == key and reason in r for f, k, r in err.value.problems), \
        err.value.problems
    assert main(["run", str(path)]) == 2
    message = capsys.readouterr().err
    assert str(path) in message and key in message and "Traceback" not in message
    assert fake.calls == 0 and not (tmp_path / "out").exists()


def test_compare_at_speeds_writes_a_row_per_curve_and_speed(tmp_path, fake):
    path = study_file(tmp_path)
    table = tmp_path / "speeds.csv"
    assert main(["compare", str(path), "--curve", "initial", "--curve", "parabola",
                 "--speed", "80", "--speed", "95", "--out", str(table)]) == 0
    lines = table.read_text().splitlines()
    header = lines[0].split(",")
    assert {"curve", "speed_kmh", "criterion", "QF1", "QF2", "PCT_standing",
            "PCT_seated"} <= set(header)
    rows = [dict(zip(header, line.split(","))) for line in lines[1:]]
    assert [(r["curve"], float(r["speed_kmh"])) for r in rows] == [
        ("initial", 80.0), ("initial", 95.0), ("parabola", 80.0), ("parabola", 95.0)]
    for r in rows:  # the study's criterion is QF1 with the paper's settings
        assert float(r["criterion"]) == float(r["QF1"]) > 0
    with pytest.raises(SystemExit) as exit_code:  # argparse: a message and exit code 2
        main(["compare", str(path), "--speed", "1000"])
    assert exit_code.value.code == 2


def test_noise_fit_recovers_a_parabola_and_measures_added_noise():
    from tcsim.study.noise import fit
    t = 1e-3 * np.arange(-4, 5)
    smooth = 0.7 + 2.0 * t + 50.0 * t**2
    exact = fit(t, smooth)
    assert exact["slope"] == pytest.approx(2.0, rel=1e-9) and exact["noise"] < 1e-12
    rough = fit(t, smooth + 1e-3 * (-1.0) ** np.arange(t.size))
    assert 0.5e-3 < rough["noise"] < 1.5e-3
    assert rough["resolvable_step"] == pytest.approx(rough["noise"] / abs(rough["slope"]))


def test_a_case_by_a_lim_runs_at_the_formula_speed_with_its_own_files(tmp_path):
    study = load_study(case_study(tmp_path, cases="""
        cases:
          - {a_lim: 0.6}
          - {name: rigid, speed_kmh: 87.33, vehicle: variants/friction_0.2, track: rigid}
        """))
    fast, rigid = study.cases
    # v = sqrt(R (h + 153 a_lim) / 11.8) for R = 1200 m, h = 75 mm: 130.241 km/h
    assert fast.speed_kmh == pytest.approx(np.sqrt(1200 * (75 + 153 * 0.6) / 11.8), rel=1e-12)
    assert fast.name == "v130.241" and fast.vehicle_path == study.vehicle_path
    assert rigid.vehicle_path.name == "friction_0.2.yaml" and rigid.track_path.name == "rigid.yaml"
    assert study.l0 == 30.0  # the TC keeps the route's length
    # the resolved study loads again as the same cases
    again = tmp_path / "resolved.yaml"
    again.write_text(study.resolved_yaml())
    assert [c.to_dict() for c in load_study(again).cases] == [c.to_dict() for c in study.cases]


def test_a_moved_result_folder_holds_the_cases_own_files(tmp_path, fake):
    from tcsim.model.parameters import load_track, load_vehicle
    from tcsim.study.folder import model_file
    path = case_study(tmp_path, i_lim=2, cases="""
        cases:
          - {speed_kmh: 80}
          - {name: wet, speed_kmh: 87.33, vehicle: variants/friction_0.2, track: rigid}
        """)
    run_study(load_study(path), progress=lambda line: None)
    moved = tmp_path / "elsewhere" / "moved"
    moved.parent.mkdir()
    (tmp_path / "out").rename(moved)
    resolved = (moved / "resolved.yaml").read_text()
    body = resolved.split("\n", 1)[1]                       # below the header's origin
    assert str(tmp_path) not in body and "site-packages" not in body
    again = load_study(moved / "resolved.yaml")
    wet = again.cases[1]
    assert wet.vehicle_path == (moved / "models" / "vehicle_friction_0.2.yaml").resolve()
    assert load_vehicle(wet.vehicle_path).friction == 0.2
    assert load_track(wet.track_path).rigid and not load_track(again.cases[0].track_path).rigid
    # the case's reference run names the same copies
    info = json.loads((moved / "runs" / "initial" / "wet" / "run.json").read_text())
    assert model_file(moved / "runs" / "initial" / "wet", info, "vehicle") == wet.vehicle_path


def test_noise_command_near_a_smooth_criterion_finds_its_slope_and_little_noise(tmp_path, fake,
                                                                               capsys):
    path = case_study(tmp_path)
    assert main(["noise", str(path), "--points", "2", "--step", "0.01"]) == 0
    result = json.loads((tmp_path / "out" / "noise" / "noise.json").read_text())
    rows = (tmp_path / "out" / "noise" / "noise.csv").read_text().splitlines()
    assert rows[0].split(",")[-2:] == ["v80", "v95"] and len(rows) == 1 + 5
    units = (tmp_path / "out" / "noise" / "noise_units.csv").read_text().splitlines()
    assert units[1:] == ["t,-", "QF,m/s^3", "fit,m/s^3", "residual,m/s^3", "status,", "reason,",
                         "v80,m/s^3", "v95,m/s^3"]
    assert result["units"]["slope"] == "m/s^3" and result["units"]["noise_relative"] == "-"
    # the stand-in's criterion is smooth in the coefficients: a clear slope, noise far below it
    assert result["ok"] == 5 and abs(result["slope"]) > 0
    assert result["resolvable_step"] < 0.1 * 0.01  # a tenth of the step shows the slope
    out = capsys.readouterr().out
    assert "smallest resolvable step" in out and "noise: t = +0.02: ok" in out
    assert "(5/5 evaluations in " in out
    assert main(["noise", str(path), "--direction", "A7"]) == 2  # degree 5: A5, A4 only


def test_report_of_design_studies_writes_design_csv_from_their_bands(tmp_path, fake):
    folder = tmp_path / "design"
    study = load_study(case_study(tmp_path, objective="objective: {aggregate: max, "
                                  "relative: true}\n"), output=folder / "cases")
    run_study(study, progress=lambda line: None)
    assert main(["report", str(folder)]) == 0
    [row] = list(csv.DictReader(open(folder / "design.csv")))
    assert row["study"] == "cases" and row["aggregate"] == "relative max"
    assert row["cases"] == "v80=80km/h;v95=95km/hx3" and row["QF_initial"] == "1.0"
    units = dict(line.split(",") for line in (folder / "design_units.csv").read_text().splitlines())
    # a relative objective's values are ratios (the initial curve's is 1); its cases' are not
    assert units["QF_optimum"] == "-" and units["noise_relative"] == "-"
    best = json.loads((folder / "cases" / "best.json").read_text())
    assert best["units"]["QF"] == "-" and best["units"]["QF_cases"] == "m/s^3"
    page = (folder / "cases" / "report.html").read_text()
    assert re.search(r"done: QF1 \S+ -, ", page) and "<th>optimum [m/s^3]</th>" in page
    band = [line.split(",") for line in (folder / "cases" / "band.csv").read_text().splitlines()[1:]]
    value = {(r[1], float(r[2])): float(r[5]) for r in band}
    worst = max(value[("best", v)] / value[("initial", v)] for v in (80.0, 87.5, 95.0))
    assert float(row["band_worst_vs_initial"]) == pytest.approx(worst, rel=1e-12)

