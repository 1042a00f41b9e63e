"""The families of practice in the study layer: initial curve, --curve, band comparators,
result files and bad input through the CLI."""

import csv
import json

import pytest
from fakes import StepJerk, run_study, study_file, use_simulator

from tcsim.geometry import FAMILIES, FamilyCurve, TransitionCurve, standard_curve
from tcsim.study.cli import main
from tcsim.study.folder import curve_of, named_curve
from tcsim.study.schema import load_study

MULTIPLIER = {"clothoid": 1.0, "cosine": 1.5707963267948966, "sine": 2.0, "helmert": 2.0,
              "bloss": 1.5, "viennese": 2.1875}


@pytest.fixture
def step(monkeypatch):
    return use_simulator(monkeypatch, StepJerk())


def test_compare_takes_every_family_at_its_own_length(tmp_path, step, capsys):
    path = study_file(tmp_path, extra="route: {viennese_cg_height_m: 1.8}\n")
    out = tmp_path / "table.csv"
    args = ["compare", str(path), "--out", str(out), "--keep-runs", str(tmp_path / "kept")]
    for family in FAMILIES:
        args += ["--curve", family]
    assert main(args) == 0
    rows = {r["curve"]: r for r in csv.DictReader(open(out))}
    assert set(rows) == set(FAMILIES)
    v = load_study(path).speed
    for family, row in rows.items():
        # (4.4) with the multiplier of the family's own cant ramp: l0 = m H v / f
        assert float(row["l0"]) == pytest.approx(MULTIPLIER[family] * 0.075 * v / 0.056, rel=1e-9)
        assert row["status"] == "ok"
    info = json.loads((tmp_path / "kept" / "short" / "viennese" / "run.json").read_text())
    assert info["family"] == "viennese" and info["ifc_type"] == "VIENNESEBEND"
    assert info["cg_height"] == 1.8 and info["coefficients"] is None
    assert curve_of(info) == FamilyCurve("viennese", 1200.0, 0.075, info["l0"], 1.8)
    calls = step.calls
    assert main(args) == 0 and step.calls == calls  # the runs are found again


def test_simulate_a_family(tmp_path, step, capsys):
    path = study_file(tmp_path)
    assert main(["simulate", str(path), "--curve", "helmert"]) == 0
    info = json.loads((tmp_path / "out" / "simulate_helmert" / "run.json").read_text())
    assert info["family"] == "helmert" and info["ifc_type"] == "HELMERTCURVE"
    assert "helmert curve: ok" in capsys.readouterr().out


def test_bloss_by_name_is_the_standard_curve(tmp_path, step):
    # Route 1's set-up: the Bloss family at its length is the paper's initial curve (4.1)
    study = load_study(study_file(tmp_path, extra="route: {l0: null}\n"))
    bloss = named_curve(study, "bloss")
    assert bloss.l0 == pytest.approx(study.initial.l0, rel=1e-12)
    assert study.initial == standard_curve(5, 1200.0, 0.075, study.l0)


def test_a_family_as_initial_curve(tmp_path, monkeypatch):
    from fakes import FakeSimulation
    fake = use_simulator(monkeypatch, FakeSimulation())
    extra = "route: {initial_curve: cosine, l0: null, degree: 7}\n"
    study = load_study(study_file(tmp_path, i_lim=4, extra=extra))
    assert isinstance(study.initial, FamilyCurve) and study.initial.family == "cosine"
    assert study.l0 == pytest.approx(MULTIPLIER["cosine"] * 0.075 * study.speed / 0.056, rel=1e-9)
    # the optimizer keeps the polynomials: it starts from the degree-7 one nearest the cosine
    assert isinstance(study.start, TransitionCurve) and study.start.degree == 7
    assert abs(study.start.g(0.0, 1)) < 1e-12 and abs(study.start.g(1.0, 1)) < 1e-12
    best = run_study(study, progress=lambda line: None)
    out = tmp_path / "out"
    initial = json.loads((out / "runs" / "initial" / "run.json").read_text())
    assert initial["family"] == "cosine"                 # the reference run is the family
    assert best["initial_family"]["family"] == "cosine"
    assert list(best["coefficients"]) == [f"A{j}" for j in range(7, 2, -1)]
    assert (out / "figures" / "curvature.png").exists()
    # evaluation 1 is the polynomial start, simulated: not the family's initial run
    first = json.loads((out / "evaluations.jsonl").read_text().splitlines()[0])
    assert first["simulated"] and "reused" not in first
    assert first["QF"] != initial["QF"]
    # simulations: initial + parabola + every simulated evaluation + the optimum's run
    assert fake.calls == 2 + best["evaluations"] + 1


@pytest.mark.parametrize("route, key, message", [
    ("{initial_curve: viennese, viennese_cg_height_m: null}", "route.viennese_cg_height_m",
     "must not be empty"),
    ("{initial_curve: viennese, viennese_cg_height_m: 1800}", "route.viennese_cg_height_m",
     "in metres"),
    ("{initial_curve: viennese, viennese_cg_height_m: -0.5}", "route.viennese_cg_height_m",
     "outside the plausible range"),
    ("{initial_curve: viennese, viennese_cg_height_m: tall}", "route.viennese_cg_height_m",
     "expected a number"),
    ("{initial_curve: wiener_bogen}", "route.initial_curve", "a family (clothoid, cosine"),
    ("{initial_curve: VIENNESEBEND}", "route.initial_curve", "IFC's VIENNESEBEND is viennese"),
])
def test_bad_family_input_is_exit_2(tmp_path, capsys, route, key, message):
    path = study_file(tmp_path, extra=f"route: {route}\n")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: {key}:" in err and message in err
    assert not (tmp_path / "out").exists()


def test_bad_band_curve_is_exit_2(tmp_path, capsys):
    path = study_file(tmp_path, extra="band_curves: [bloss, klein]\n")
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: band_curves[2]: 'klein' is not a family" in err
    assert not (tmp_path / "out").exists()


def test_an_ifc_name_gets_the_family_name(tmp_path, step, capsys):
    path = study_file(tmp_path)
    assert main(["compare", str(path), "--curve", "LinearTransition"]) == 2
    assert "IFC's LINEARTRANSITION is clothoid here" in capsys.readouterr().err
    assert step.calls == 0


def test_noise_near_a_family_is_exit_2(tmp_path, step, capsys):
    path = study_file(tmp_path)
    assert main(["noise", str(path), "--curve", "sine"]) == 2
    assert "not a polynomial" in capsys.readouterr().err and step.calls == 0


def test_band_curves_run_across_the_band(tmp_path, monkeypatch):
    from fakes import FakeSimulation
    use_simulator(monkeypatch, FakeSimulation())
    cases = "cases: [{speed_kmh: 80}, {speed_kmh: 100}]\nband_curves: [viennese, helmert]\n"
    folder = tmp_path / "design"
    study = load_study(study_file(tmp_path, i_lim=2, extra=cases), output=folder / "short")
    best = run_study(study, progress=lambda line: None)
    assert best["admissible"]
    rows = list(csv.DictReader(open(folder / "short" / "band.csv")))
    assert {r["curve"] for r in rows} == {"initial", "parabola", "best", "viennese", "helmert"}
    assert sorted({float(r["speed_kmh"]) for r in rows}) == [80.0, 90.0, 100.0]
    assert (folder / "short" / "figures" / "criterion_speed.png").exists()
    # the design table: the optimum's worst ratio to any family over the band
    assert main(["report", str(folder)]) == 0
    [row] = list(csv.DictReader(open(folder / "design.csv")))
    value = {(r["curve"], float(r["speed_kmh"])): float(r["criterion"]) for r in rows}
    worst = max(value[("best", v)] / value[(f, v)] for f in ("viennese", "helmert")
                for v in (80.0, 90.0, 100.0))
    assert float(row["band_worst_vs_families"]) == pytest.approx(worst, rel=1e-12)
