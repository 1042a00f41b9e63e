"""The study runner end to end with a cheap stand-in for the simulation (files, best.json,
journal reuse, report, CLI), and the smoke study with the real simulation."""

import csv
import json
import multiprocessing
import textwrap
from pathlib import Path

import pytest
from fakes import REPO, run_study, study_file

from tcsim.study import evaluator
from tcsim.study.cli import main
from tcsim.study.report import penalty_peaks
from tcsim.study.schema import load_study


def test_run_writes_every_result_and_a_rerun_simulates_nothing(tmp_path, fake):
    study = load_study(study_file(tmp_path))
    best = run_study(study, progress=lambda line: None)
    out = tmp_path / "out"
    for name in ("resolved.yaml", "evaluations.jsonl", "best.json", "runs/initial/timeseries.csv",
                 "runs/parabola/run.json", "runs/best/solution.txt", "runs/initial/solution.txt"):
        assert (out / name).exists(), name
    figures = {p.stem for p in (out / "figures").glob("*.png")}
    assert figures >= {"curvature", "ramp_slope", "body_displacement", "body_acceleration",
                       "body_jerk", "wheelset_acceleration", "creepages", "qf_evaluations",
                       "qf_distance"}
    saved = json.loads((out / "best.json").read_text())
    for key in ("degree", "R", "H", "l0", "speed_kmh", "coefficients", "formula", "QF",
                "QF_initial", "QF_parabola", "evaluations", "versions"):
        assert key in saved, key
    assert set(saved["versions"]) >= {"tcsim", "exudyn", "numpy", "scipy", "python"}
    assert saved["formula"].startswith("y = 1/1200 * (")
    # the coefficients meet IDZ=1, and the optimum is not worse than the Bloss start
    assert 20 * saved["coefficients"]["A5"] + 12 * saved["coefficients"]["A4"] \
        + 6 * saved["coefficients"]["A3"] == pytest.approx(1.0)
    journal = [json.loads(line) for line in (out / "evaluations.jsonl").read_text().splitlines()]
    assert journal[0]["QF"] == pytest.approx(saved["QF_initial"])  # evaluation 1: initial curve
    assert saved["QF"] <= saved["QF_initial"] and saved["QF"] == best["QF"]
    assert saved["QF"] == pytest.approx(saved["QF_best_run"], rel=1e-9)
    assert 1 <= saved["evaluations"] <= 12
    assert sum(r["simulated"] for r in journal) == saved["evaluations"]
    # simulations: initial (also evaluation 1) + parabola + new evaluations + best run
    assert fake.calls == 2 + (saved["evaluations"] - 1) + 1

    calls = fake.calls
    again = run_study(load_study(study_file(tmp_path)), progress=lambda line: None)
    assert fake.calls == calls and again["new_evaluations"] == 0
    assert again["QF"] == saved["QF"]


def test_progress_line_per_evaluation(tmp_path, fake):
    lines = []
    run_study(load_study(study_file(tmp_path, i_lim=3)), progress=lines.append)
    evals = [line for line in lines if " eval " in line]
    assert len(evals) >= 3
    # the start is the initial curve's run, reused; the time left comes with the new ones
    assert "QF1" in evals[0] and "best" in evals[0] and evals[0].endswith("(1/3 simulations, reused)")
    assert any(" left)" in line and "/3 simulations in " in line for line in evals[1:])


@pytest.mark.slow  # starts other processes
def test_multi_route_study_writes_table2_report(tmp_path, fake):
    path = tmp_path / "two.yaml"
    path.write_text(textwrap.dedent(f"""
        extends: {study_file(tmp_path, i_lim=3)}
        output: {tmp_path / 'multi'}
        studies:
          - {{name: a}}
          - {{name: b, objective: {{criterion: QF2}}}}
        """))
    # two worker processes; forked, they inherit the stand-in simulation
    workers = "2" if multiprocessing.get_start_method() == "fork" else "1"
    assert main(["run", str(path), "--workers", workers]) == 0
    rows = list(csv.DictReader(open(tmp_path / "multi" / "report.csv")))
    assert [(r["route"], r["criterion"]) for r in rows] == [("a", "QF1"), ("b", "QF2")]
    units = dict(line.split(",") for line in open(tmp_path / "multi" / "report_units.csv").read().splitlines())
    assert units["QF_optimum"] == "m/s^3" and units["H_mm"] == "mm" and units["ratio"] == "-"
    for r in rows:
        assert float(r["QF_optimum"]) <= float(r["QF_initial"])
        assert r["coefficients"].startswith("A5=") and float(r["l0"]) == 30.0
        records = [json.loads(line) for line in open(tmp_path / "multi" / r["route"] / "evaluations.jsonl")]
        best = min((rec for rec in records if rec["status"] == "ok"), key=lambda rec: rec["QF"])
        assert int(r["best_evaluation"]) == best["i"]
        assert int(r["penalty_peaks"]) == penalty_peaks(records)
        a = {int(t.split("=")[0][1:]): float(t.split("=")[1]) for t in r["coefficients"].split(";")}
        # g'(u) = 6 A3 + 24 A4 u + 60 A5 u^2 (IDZ=1, degree 5)
        assert float(r["slope_start"]) == pytest.approx(6 * a[3], abs=1e-6)
        assert float(r["slope_end"]) == pytest.approx(6 * a[3] + 24 * a[4] + 60 * a[5], abs=1e-5)
    assert "| a | QF1 | 5 |" in (tmp_path / "multi" / "report.md").read_text()
    (tmp_path / "multi" / "report.md").unlink()
    assert main(["report", str(tmp_path / "multi")]) == 0
    assert (tmp_path / "multi" / "report.md").exists()


def test_penalty_peaks_count_runs_of_rejected_curves():
    status = ["ok", "geometry", "geometry", "ok", "geometry", "ok", "ok", "geometry"]
    assert penalty_peaks([{"status": s} for s in status]) == 3
    assert penalty_peaks([{"status": "ok"}]) == 0


def test_simulate_command_and_missing_best(tmp_path, fake, capsys):
    path = study_file(tmp_path)
    assert main(["simulate", str(path), "--curve", "best"]) == 2
    assert "run the study first" in capsys.readouterr().err
    assert main(["simulate", str(path), "--curve", "parabola", "--out", str(tmp_path / "p")]) == 0
    info = json.loads((tmp_path / "p" / "run.json").read_text())
    assert info["degree"] == 3 and info["l0"] == pytest.approx(48.73 / 1.5, abs=0.01)
    assert (tmp_path / "p" / "timeseries.csv").exists()


def test_view_without_display_says_so(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    solution = tmp_path / "solution.sol"
    solution.write_bytes(b"EXUBIN\n")
    assert main(["view", str(solution)]) == 2
    assert "no display" in capsys.readouterr().err


@pytest.mark.slow
def test_smoke_study_end_to_end(tmp_path):
    out = tmp_path / "smoke"
    assert main(["run", str(REPO / "studies" / "smoke.yaml"), "--out", str(out)]) == 0
    best = json.loads((out / "best.json").read_text())
    assert best["evaluations"] <= 4 and best["QF"] <= best["QF_initial"]
    assert best["QF_initial"] > 0 and best["QF_parabola"] > 0
    assert (out / "figures" / "qf_evaluations.png").exists()
    again = run_study(load_study(REPO / "studies" / "smoke.yaml", output=out),
                             progress=lambda line: None)
    assert again["new_evaluations"] == 0
    # the viewer's rebuilt system matches the solution file of the optimum run
    from exudyn.utilities import LoadSolutionFile

    from tcsim.study.viewer import rebuild
    system = rebuild(out / "runs" / "best")
    solution = LoadSolutionFile(str(out / "runs" / "best" / "solution.sol"), verbose=False)
    assert solution["columnsExported"][0] == system.mbs.systemData.ODE2Size()
    assert solution["nRows"] > 10


KILLED_RUN = """
import sys, time
from types import SimpleNamespace
sys.path.insert(0, {tests!r})
from fakes import FakeSimulation
from fakes import run_study
from tcsim.study import evaluator
from tcsim.study.schema import load_study
fake = FakeSimulation()
def slow(*args, **kwargs):
    time.sleep(0.2)
    return fake(*args, **kwargs)
evaluator.simulate = slow
evaluator.load_models = lambda study: (SimpleNamespace(contact_distance=1.5, semi_wheelbase=3.16), None)
run_study(load_study({study!r}), progress=lambda line: None)
"""


@pytest.mark.slow  # starts other processes
def test_a_killed_run_resumes_where_it_stopped(tmp_path, fake):
    import signal as sig
    import subprocess
    import sys
    import time

    for folder in ("ref", "run"):
        (tmp_path / folder).mkdir()
    reference = run_study(load_study(study_file(tmp_path / "ref", i_lim=20)),
                                 progress=lambda line: None)
    path = study_file(tmp_path / "run", i_lim=20)
    journal = tmp_path / "run" / "out" / "evaluations.jsonl"
    script = KILLED_RUN.format(tests=str(Path(__file__).parent), study=str(path))
    proc = subprocess.Popen([sys.executable, "-c", script])
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        if journal.exists() and sum('"simulated": true' in line
                                    for line in journal.read_text().splitlines()) >= 4:
            break
        time.sleep(0.05)
    proc.send_signal(sig.SIGKILL)
    proc.wait()
    done = sum(json.loads(line)["simulated"] for line in journal.read_text().splitlines())
    assert 4 <= done < reference["evaluations"]
    resumed = run_study(load_study(path), progress=lambda line: None)
    assert resumed["new_evaluations"] == reference["evaluations"] - done
    assert resumed["evaluations"] == reference["evaluations"]
    assert resumed["coefficients"] == reference["coefficients"] and resumed["QF"] == reference["QF"]


def test_workers_on_a_single_route_of_one_case_are_ignored_with_a_warning(tmp_path, fake,
                                                                         monkeypatch, capsys):
    def no_pool(workers):
        raise AssertionError("a worker pool for one simulation at a time")

    monkeypatch.setattr(evaluator, "ProcessSimulation", no_pool)
    assert main(["run", str(study_file(tmp_path, i_lim=2)), "--workers", "2"]) == 0
    assert "--workers 2 is ignored" in capsys.readouterr().err
    assert fake.calls > 0 and (tmp_path / "out" / "best.json").exists()
