"""Journal and resume: an interrupted optimization continues and loses nothing; a finished one
reruns without a single new evaluation."""

import json

import numpy as np
import pytest

from tcsim.optimize import PenaltySettings, minimize_with_penalty
from tcsim.study.folder import JOURNAL as FILENAME
from tcsim.study.journal import Journal, JournalMismatch, read_records

POWELL = {"xtol": 1e-4, "ftol": 1e-4, "initial_step": 0.5}
SETTINGS = PenaltySettings(outer_iterations=10)


def constraint(x):
    return {"sum": float(x[0] + x[1] - 2.0)}


class Killed(Exception):
    pass


class Simulation:
    """f = (x1 - 2)^2 + (x2 - 1)^2 + 1; raises Killed on call number ``kill_at``."""

    def __init__(self, kill_at=None):
        self.calls, self.kill_at = 0, kill_at

    def __call__(self, x):
        self.calls += 1
        if self.calls == self.kill_at:
            raise Killed()
        return {"QF": float((x[0] - 2) ** 2 + (x[1] - 1) ** 2 + 1), "status": "ok", "reason": ""}


def run(folder, sim, i_lim=1000):
    return minimize_with_penalty(sim, [0.0, 0.0], constraint, settings=SETTINGS, i_lim=i_lim,
                                 powell=POWELL, journal=Journal(folder / FILENAME, "fp"))


def test_interrupted_run_continues_and_a_finished_one_does_no_new_evaluation(tmp_path):
    reference = minimize_with_penalty(Simulation(), [0.0, 0.0], constraint, settings=SETTINGS,
                                      i_lim=1000, powell=POWELL)
    assert reference.stop_reason == "converged"
    total = reference.n_simulations

    k = 23
    with pytest.raises(Killed):
        run(tmp_path, Simulation(kill_at=k + 1))
    assert sum(r["simulated"] for r in read_records(tmp_path / FILENAME)) == k

    resumed_sim = Simulation()
    resumed = run(tmp_path, resumed_sim)
    assert resumed_sim.calls == total - k
    assert resumed.n_simulations == total and resumed.n_new_simulations == total - k
    assert resumed.x.tolist() == reference.x.tolist()
    assert [r["params"] for r in resumed.history] == [r["params"] for r in reference.history]

    again_sim = Simulation()
    again = run(tmp_path, again_sim)
    assert again_sim.calls == 0 and again.n_new_simulations == 0
    assert again.x.tolist() == reference.x.tolist()
    records = read_records(tmp_path / FILENAME)
    assert len({tuple(r["params"]) for r in records}) == len(records)  # nothing twice


def test_budget_reached_rerun_is_free_and_raising_the_budget_continues(tmp_path):
    first = run(tmp_path, Simulation(), i_lim=15)
    assert first.stop_reason == "i_lim" and first.n_simulations == 15
    sim = Simulation()
    assert run(tmp_path, sim, i_lim=15).n_new_simulations == 0 and sim.calls == 0
    more = Simulation()
    longer = run(tmp_path, more, i_lim=25)
    assert more.calls == 10 and longer.n_simulations == 25


def test_a_partial_last_line_from_a_kill_is_dropped(tmp_path):
    journal = Journal(tmp_path / FILENAME, "fp")
    full = {"status": "ok", "violation": 0.0, "simulated": True, "phi": 1.0}
    journal.append({"i": 1, "params": [0.1, 0.2], "QF": 1.0, **full})
    with open(tmp_path / FILENAME, "a") as fh:
        fh.write('{"i": 2, "params": [0.3')  # killed while writing
    records = Journal(tmp_path / FILENAME, "fp").records()
    assert [r["i"] for r in records] == [1]
    Journal(tmp_path / FILENAME, "fp").append({"i": 2, "params": [0.3, 0.4], "QF": 2.0, **full})
    lines = (tmp_path / FILENAME).read_text().splitlines()
    assert [json.loads(line)["i"] for line in lines] == [1, 2]


def test_floats_come_back_exactly(tmp_path):
    x = [0.1 + 0.2, -1.0 / 3.0, np.float64(2.0) ** 0.5]
    Journal(tmp_path / FILENAME, "fp").append({"params": x})
    assert read_records(tmp_path / FILENAME)[0]["params"] == [float(v) for v in x]


def test_journal_of_another_study_is_refused(tmp_path):
    Journal(tmp_path / FILENAME, "one").append({"params": [1.0]})
    with pytest.raises(JournalMismatch, match="other settings"):
        Journal(tmp_path / FILENAME, "two").records()
