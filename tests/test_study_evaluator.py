"""The Evaluator (a curve in every case: quality, safety, aggregate) and the one entry point,
tcsim.run, with the tests' stand-in simulation."""

import pytest
from fakes import study_file

import tcsim
from tcsim.config import ArgumentError
from tcsim.study import load_study
from tcsim.study.evaluator import Evaluator

CASES = "cases: [{speed_kmh: 80}, {speed_kmh: 95, weight: 3}]\n"


def test_the_evaluator_owns_its_pool_and_closes_it(tmp_path, fake):
    study = load_study(study_file(tmp_path, extra=CASES))
    with Evaluator(study, workers=2) as evaluator:
        pool = evaluator.simulator.pool
        assert evaluator.side_by_side
    with pytest.raises(RuntimeError):  # shut down with the block
        pool.submit(print)
    with Evaluator(study) as evaluator:  # one process: the simulation itself, nothing to close
        assert not evaluator.side_by_side and evaluator.runs_here


def test_an_evaluation_is_the_weighted_mean_of_its_cases(tmp_path, fake):
    study = load_study(study_file(tmp_path, extra=CASES))
    with Evaluator(study) as evaluator:
        record = evaluator.evaluate(study.initial)
    assert fake.calls == 2 and record["status"] == "ok"
    values = record["cases"]
    assert record["QF"] == pytest.approx((values["v80"] + 3 * values["v95"]) / 4, rel=1e-12)
    # the same curve alone at each case's speed: the same values
    for name, speed in (("v80", 80.0), ("v95", 95.0)):
        alone = load_study(study_file(tmp_path), route={"speed_kmh": speed, "l0": study.l0})
        with Evaluator(alone) as single:
            assert single.evaluate(study.initial)["QF"] == values[name]


def test_tcsim_run_is_study_run(tmp_path, fake):
    study = load_study(study_file(tmp_path, i_lim=3))
    by_function = tcsim.run(study, progress=False)
    by_method = study.run(progress=False)
    assert by_function.best["coefficients"] == by_method.best["coefficients"]
    assert by_function.QF == by_method.QF and by_function.out_dir is None
    with pytest.raises(ArgumentError, match="tcsim.run: study: expected a Study or MultiStudy"):
        tcsim.run("smoke")
