"""A multi-route study on a Dask LocalCluster of two worker processes (tcsim.study.cluster):
simulations on the workers, every file written by the client, a rerun simulating nothing, a
worker killed mid-study costing nothing; the scheduler setting and the error without dask."""

import json
import os
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import pytest
from fakes import run_study

from tcsim.study import evaluator
from tcsim.study.cli import main
from tcsim.study.schema import StudyError, load_study

REPO = Path(__file__).resolve().parents[1]
SMOKE = REPO / "studies" / "smoke.yaml"


def two_routes(folder: Path, extends: Path = SMOKE, extra: str = "") -> Path:
    """A two-route study: the smoke route with QF1 (a) and QF2 (b), three simulations each."""
    path = folder / "two.yaml"
    path.write_text(textwrap.dedent(f"""
        extends: {extends}
        name: two
        output: {folder / 'multi'}
        optimizer: {{i_lim: 3}}
        studies:
          - {{name: a}}
          - {{name: b, objective: {{criterion: QF2}}}}
        """) + extra)
    return path


def logged(function, log: Path, die_at: int | None = None):
    """``function`` (evaluator.simulate or a stand-in) that appends "pid out_dir" to ``log`` on
    every call; the call number ``die_at`` kills its worker process once, before simulating.
    A closure, so cloudpickle sends it by value to the workers."""
    def simulate(route, vehicle, track, speed, settings=None, out_dir=None):
        calls = len(log.read_text().splitlines()) if log.exists() else 0
        marker = log.with_suffix(".died")
        if die_at is not None and calls + 1 == die_at and not marker.exists():
            marker.write_text(str(os.getpid()))
            os._exit(1)
        with open(log, "a") as fh:
            fh.write(f"{os.getpid()} {out_dir}\n")
        return function(route, vehicle, track, speed, settings=settings, out_dir=out_dir)
    return simulate


def calls_of(log: Path) -> list:
    return [line.split(" ", 1) for line in log.read_text().splitlines()] if log.exists() else []


def journal(folder: Path) -> list:
    return [json.loads(line) for line in (folder / "evaluations.jsonl").read_text().splitlines()]


def expected_simulations(best: dict) -> int:
    """initial + parabola + the evaluations after the first + the best run unless the start
    was best (its run is copied from runs/initial)."""
    return 2 + best["evaluations"] - 1 + (best["coefficients"] != best["initial_curve"])


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed "
                                      "(the extra: pip install -e '.[dask]')")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        yield cluster


def check_client_wrote_everything(multi: Path, calls: list, names=("a", "b")):
    # the workers simulated (two processes, not this one) and never wrote into the study folder
    pids = {pid for pid, _ in calls}
    assert str(os.getpid()) not in pids and len(pids) >= 2
    assert all(out == "None" or not out.startswith(str(multi)) for _, out in calls)
    for name in names:
        folder = multi / name
        best = json.loads((folder / "best.json").read_text())
        records = journal(folder)
        assert [r["i"] for r in records] == list(range(1, len(records) + 1))  # no record twice
        assert sum(r["simulated"] for r in records) == best["evaluations"]
        for label in ("initial", "parabola", "best"):
            assert (folder / "runs" / label / "timeseries.csv").stat().st_size > 0, label
    assert (multi / "report.csv").exists()


@pytest.mark.slow
def test_two_route_smoke_study_on_a_local_cluster(tmp_path, cluster, monkeypatch):
    log = tmp_path / "calls.log"
    monkeypatch.setattr(evaluator, "simulate", logged(evaluator.simulate, log))
    study = two_routes(tmp_path)
    assert main(["run", str(study), "--scheduler", cluster.scheduler_address]) == 0
    multi = tmp_path / "multi"
    check_client_wrote_everything(multi, calls_of(log))
    bests = [json.loads((multi / n / "best.json").read_text()) for n in ("a", "b")]
    assert [b["criterion"] for b in bests] == ["QF1", "QF2"]
    assert all(b["QF"] <= b["QF_initial"] and b["QF_parabola"] > 0 for b in bests)
    assert (multi / "a" / "runs" / "initial" / "solution.sol").stat().st_size > 0
    assert len(calls_of(log)) == sum(expected_simulations(b) for b in bests)

    # again, from the YAML setting: journals and reference runs reused, no simulation
    n_calls = len(calls_of(log))
    again = two_routes(tmp_path, extra=f"scheduler: {cluster.scheduler_address}\n")
    assert main(["run", str(again)]) == 0
    assert len(calls_of(log)) == n_calls
    for name, before in zip(("a", "b"), bests):
        after = json.loads((multi / name / "best.json").read_text())
        assert after["new_evaluations"] == 0 and after["QF"] == before["QF"]


@pytest.mark.slow  # starts other processes
def test_a_killed_worker_costs_nothing(tmp_path, cluster, monkeypatch):
    """A worker dies in the middle of the study (at the 6th of its eight simulations); the
    scheduler runs that simulation again on a worker, and the study ends as it does serially."""
    import cloudpickle
    import fakes as stand_in  # the tests' stand-in simulation

    monkeypatch.setattr(evaluator, "load_models",
                        lambda study: (SimpleNamespace(contact_distance=1.5, semi_wheelbase=3.16), None))
    base = stand_in.study_file(tmp_path)  # the runner tests' short route (i_lim: two_routes')
    monkeypatch.setattr(evaluator, "simulate", stand_in.FakeSimulation())
    (tmp_path / "serial").mkdir()
    serial = {s.name: run_study(s, progress=lambda line: None)
              for s in load_study(two_routes(tmp_path / "serial", base)).studies}

    log = tmp_path / "calls.log"
    monkeypatch.setattr(evaluator, "simulate", logged(stand_in.FakeSimulation(), log, die_at=6))
    cloudpickle.register_pickle_by_value(stand_in)
    try:
        assert main(["run", str(two_routes(tmp_path, base)), "--scheduler",
                     cluster.scheduler_address]) == 0
    finally:
        cloudpickle.unregister_pickle_by_value(stand_in)
    assert log.with_suffix(".died").exists()
    multi = tmp_path / "multi"
    # the worker that died took a task too (under load the other may have run all the rest)
    died = [log.with_suffix(".died").read_text(), "None"]
    check_client_wrote_everything(multi, calls_of(log) + [died])
    for name, reference in serial.items():
        best = json.loads((multi / name / "best.json").read_text())
        assert best["coefficients"] == reference["coefficients"] and best["QF"] == reference["QF"]
        assert best["evaluations"] == reference["evaluations"]
    # every simulation once, but for a result that a dying worker held and the client had not
    # fetched yet: the scheduler computes it again (at most one per worker: one thread each)
    expected = sum(expected_simulations(b) for b in serial.values())
    assert expected <= len(calls_of(log)) <= expected + 2


def test_scheduler_setting_of_a_multi_route_study(tmp_path):
    assert load_study(two_routes(tmp_path)).scheduler is None
    assert load_study(two_routes(tmp_path, extra="scheduler: tcp://10.0.0.5:8786\n")).scheduler \
        == "tcp://10.0.0.5:8786"
    with pytest.raises(StudyError, match=r"scheduler: '10.0.0.5' is not a Dask scheduler address"):
        load_study(two_routes(tmp_path, extra="scheduler: 10.0.0.5\n"))
    single = tmp_path / "single.yaml"
    single.write_text(f"extends: {SMOKE}\nscheduler: local\n")
    with pytest.raises(StudyError, match="scheduler belongs to a multi-route study's file"):
        load_study(single)


def test_scheduler_without_dask_says_how_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    assert main(["run", str(two_routes(tmp_path)), "--scheduler", "tcp://127.0.0.1:8786"]) == 2
    err = capsys.readouterr().err
    assert "dask.distributed" in err and 'pip install -e ".[dask]"' in err
    assert not (tmp_path / "multi" / "a" / "evaluations.jsonl").exists()


@pytest.mark.slow
def test_the_cases_of_one_route_run_side_by_side_on_the_cluster(tmp_path, cluster, monkeypatch):
    log = tmp_path / "calls.log"
    monkeypatch.setattr(evaluator, "simulate", logged(evaluator.simulate, log))
    path = tmp_path / "cases.yaml"
    path.write_text(textwrap.dedent(f"""
        extends: {SMOKE}
        output: {tmp_path / 'cases'}
        optimizer: {{i_lim: 2}}
        cases: [{{speed_kmh: 80}}, {{speed_kmh: 90}}]
        """))
    assert main(["run", str(path), "--scheduler", cluster.scheduler_address]) == 0
    folder = tmp_path / "cases"
    best = json.loads((folder / "best.json").read_text())
    cases = [json.loads(line) for line in (folder / "cases.jsonl").read_text().splitlines()]
    for rec in journal(folder):
        if rec["status"] == "ok":
            assert rec["QF"] == pytest.approx(0.5 * (rec["cases"]["v80"] + rec["cases"]["v90"]))
    assert {r["case"] for r in cases} <= {"v80", "v90"} and len(cases) % 2 == 0
    assert len({pid for pid, _ in calls_of(log)}) == 2  # both workers simulated
    for label in ("initial", "parabola", "best"):
        for case in ("v80", "v90"):
            assert (folder / "runs" / label / case / "timeseries.csv").stat().st_size > 0
    assert best["QF"] <= best["QF_initial"]
