"""Kills of a study run with worker processes (issue 25, class 2): no process survives the main
one, the lock is the main process's alone, SIGTERM stops like Ctrl-C (exit 143), a lock left
by a dead holder is taken over, and the same command resumes to the uninterrupted result."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fakes import study_file, use_simulator

from tcsim.study import runner
from tcsim.study.cli import main

# real processes, and /proc to see which of them are left
pytestmark = [pytest.mark.slow, pytest.mark.skipif(not sys.platform.startswith("linux"),
                                                   reason="reads /proc")]
TESTS = Path(__file__).resolve().parent
CASES = "cases: [{speed_kmh: 80}, {speed_kmh: 87.33}, {speed_kmh: 95}]\n"
MULTI = """
studies:
  - {{name: r1, route: {{speed_kmh: 87.33}}}}
  - {{name: r2, route: {{speed_kmh: 80.0}}}}
extends: {study}
output: {out}
"""

# the CLI with a slow fake simulation that notes the pid of every process that simulates
RUN = """
import os, signal, sys, time
from types import SimpleNamespace
sys.path.insert(0, {tests!r})
from fakes import FakeSimulation
from tcsim.study import evaluator, runner
from tcsim.study.cli import main
fake = FakeSimulation()
def slow(*args, **kwargs):
    with open({pids!r}, "a") as fh:
        fh.write(f"{{os.getpid()}}\\n")
    time.sleep(0.3)
    if {kill_worker!r} and os.getpid() != MAIN and not os.path.exists({pids!r} + ".killed"):
        open({pids!r} + ".killed", "w").close()
        os.kill(os.getpid(), signal.SIGKILL)  # a worker killed (out of memory)
    return fake(*args, **kwargs)
MAIN = os.getpid()
evaluator.simulate = slow
evaluator.load_models = lambda study: (SimpleNamespace(contact_distance=1.5, semi_wheelbase=3.16),
                                    None)
runner.plots.figures = lambda *args: {{}}
sys.exit(main({argv!r}))
"""


def _dead(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return True
    return "\nState:\tZ" in state  # a zombie has ended


def _lines(path: Path) -> int:
    return len(path.read_text().splitlines()) if path.exists() else 0


def _start(tmp_path, argv, kill_worker=False):
    pids = tmp_path / "pids.txt"
    script = RUN.format(tests=str(TESTS), pids=str(pids), argv=argv, kill_worker=kill_worker)
    proc = subprocess.Popen([sys.executable, "-c", script], start_new_session=True,
                            stderr=subprocess.PIPE, text=True)
    return proc, pids


def _wait_for(condition, proc, seconds=60):
    deadline = time.time() + seconds
    while time.time() < deadline and proc.poll() is None and not condition():
        time.sleep(0.05)
    assert proc.poll() is None, proc.stderr.read()


def _no_survivor(pids: Path, main_pid: int):
    workers = {int(p) for p in pids.read_text().split()} - {main_pid}
    assert workers, "no worker process simulated"
    deadline = time.time() + 5
    while time.time() < deadline and not all(_dead(p) for p in workers):
        time.sleep(0.05)
    alive = [p for p in workers if not _dead(p)]
    for p in alive:
        os.kill(p, signal.SIGKILL)
    assert not alive, f"worker processes {alive} survived the main process"


@pytest.fixture
def fake(fake, monkeypatch):
    monkeypatch.setattr(runner.plots, "figures", lambda *args: {})  # no drawing: quick
    return fake


def _reference(tmp_path, make):
    (tmp_path / "ref").mkdir()
    path = make(tmp_path / "ref")
    assert main(["run", str(path), "--workers", "2"]) == 0
    return path


def _case_study(folder):
    return study_file(folder, i_lim=6, extra=CASES)


def _multi_study(folder):
    base = study_file(folder, i_lim=6)
    multi = folder / "multi.yaml"
    multi.write_text(MULTI.format(study=base, out=folder / "out"))
    return multi


@pytest.mark.parametrize("make, journal", [(_case_study, "cases.jsonl"),
                                           (_multi_study, "r1/evaluations.jsonl")],
                         ids=["cases", "routes"])
@pytest.mark.parametrize("sig, code, group", [
    (signal.SIGKILL, -signal.SIGKILL, False), (signal.SIGTERM, 143, False),
    (signal.SIGTERM, 143, True), (signal.SIGINT, 130, False)],
    ids=["SIGKILL", "SIGTERM", "SIGTERM to the job", "SIGINT to the main process"])
def test_a_killed_main_process_leaves_no_worker_and_the_same_command_resumes(
        tmp_path, fake, capsys, make, journal, sig, code, group):
    ref = _reference(tmp_path, make)
    (tmp_path / "run").mkdir()
    path = make(tmp_path / "run")
    out = tmp_path / "run" / "out"
    proc, pids = _start(tmp_path, ["run", str(path), "--workers", "2"])
    _wait_for(lambda: _lines(out / journal) >= 2, proc)
    if group:  # as SLURM and systemd do: every process of the job
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    if sig != signal.SIGKILL:
        assert "stopping after the simulations under way" in err and "Traceback" not in err
    _no_survivor(pids, proc.pid)
    capsys.readouterr()
    assert main(["run", str(path), "--workers", "2"]) == 0  # the same command resumes
    err = capsys.readouterr().err
    assert "another tcsim process" not in err
    for name in ("best.json", "r1/best.json", "r2/best.json"):
        if (tmp_path / "ref" / "out" / name).exists():
            done, whole = (json.loads((d / "out" / name).read_text()) for d in
                           (tmp_path / "run", tmp_path / "ref"))
            assert done["coefficients"] == whole["coefficients"] and done["QF"] == whole["QF"]
    assert ref.exists()


ORPHAN = """
import os, sys, time
from tcsim.study.lock import folder_lock
with folder_lock(sys.argv[1]):
    child = os.fork()
    if child == 0:      # a child that keeps the inherited lock and outlives its parent
        null = os.open(os.devnull, os.O_RDWR)
        for fd in (0, 1, 2):
            os.dup2(null, fd)
        time.sleep(60)
        os._exit(0)
    print(os.getpid(), child, flush=True)
    os._exit(0)         # the holder dies; its child still holds the lock
"""


def test_a_lock_whose_holder_is_dead_is_taken_over_with_a_notice(tmp_path, fake, capsys):
    out = tmp_path / "out"
    out.mkdir()
    holder = subprocess.run([sys.executable, "-c", ORPHAN, str(out)], capture_output=True,
                            text=True, timeout=30)
    dead, orphan = map(int, holder.stdout.split())
    try:
        assert main(["run", str(study_file(tmp_path, i_lim=2))]) == 0
        out_text = capsys.readouterr().out
        assert (f"its holder, pid {dead}, has ended but processes it started still hold the "
                "lock; the lock is taken over") in out_text
        assert (out / "best.json").exists()
    finally:
        os.kill(orphan, signal.SIGKILL)


def test_workers_do_not_hold_the_lock(tmp_path, monkeypatch):
    """A worker forked while the lock is held closes its copy of the descriptor."""
    from tcsim.study import lock, processes
    out = tmp_path / "out"
    out.mkdir()
    with lock.folder_lock(out):
        pool = processes.worker_pool(1)
        try:
            held = pool.submit(_lock_descriptors_open).result()
        finally:
            processes.close_pool(pool)
    assert held == []


def _lock_descriptors_open():
    return [fd for fd in os.listdir("/proc/self/fd")
            if os.path.basename(os.path.realpath(f"/proc/self/fd/{fd}")) == ".lock"]


def test_a_kill_between_best_json_and_the_figures_leaves_a_folder_a_rerun_completes(
        tmp_path, fake, monkeypatch):
    path, out = study_file(tmp_path, i_lim=3), tmp_path / "out"

    def killed(figs, folder):
        raise KeyboardInterrupt()  # as a kill at this point
    monkeypatch.setattr(runner.plots, "save", killed)
    assert main(["run", str(path)]) == 130
    monkeypatch.undo()
    use_simulator(monkeypatch, fake)
    calls = fake.calls
    assert main(["run", str(path)]) == 0
    assert fake.calls == calls and (out / "best.json").exists()
    assert sorted(p.name for p in (out / "figures").glob("*.png"))


def test_a_killed_worker_ends_the_run_with_a_message_and_the_same_command_resumes(tmp_path,
                                                                                  fake, capsys):
    path = _case_study(tmp_path)
    proc, pids = _start(tmp_path, ["run", str(path), "--workers", "2"], kill_worker=True)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert "a worker process ended abruptly" in err and "Traceback" not in err
    _no_survivor(pids, proc.pid)
    assert main(["run", str(path), "--workers", "2"]) == 0
    assert (tmp_path / "out" / "best.json").exists()
