"""Coefficient keys: the paper's names A5, A4, ... in every file and result, the power j in a
TransitionCurve, which takes either; files of the older "5" keys still read, and a study they
belong to resumes without simulating again."""

import json

import pytest
from fakes import run_study, study_file

from tcsim import geometry
from tcsim.study.schema import load_study
from tcsim.study.tables import evaluations_frame

BLOSS = {5: -0.1, 4: 0.25, 3: 0.0}


def test_a_curve_takes_the_names_the_powers_and_the_older_keys():
    by_power = geometry.TransitionCurve(5, 1200.0, 0.075, 30.0, BLOSS)
    for keys in ({"A5": -0.1, "A4": 0.25, "A3": 0.0}, {"5": -0.1, "4": 0.25, "3": 0.0},
                 {"a5": -0.1, "a4": 0.25}):
        assert geometry.TransitionCurve(5, 1200.0, 0.075, 30.0, keys) == by_power
    assert geometry.coefficient_names(BLOSS) == {"A5": -0.1, "A4": 0.25, "A3": 0.0}
    for bad in ("B5", "A", 5.5, None):
        with pytest.raises(ValueError, match="coefficient"):
            geometry.TransitionCurve(5, 1200.0, 0.075, 30.0, {bad: 0.1})


def test_a_record_round_trips_and_an_older_one_reads():
    curve = geometry.TransitionCurve(5, 1200.0, 0.075, 30.0, BLOSS)
    record = json.loads(json.dumps(geometry.curve_record(curve)))
    assert record["coefficients"] == {"A5": -0.1, "A4": 0.25, "A3": 0.0}
    older = dict(record, coefficients={"5": -0.1, "4": 0.25, "3": 0.0})
    assert geometry.curve_from_record(record) == geometry.curve_from_record(older) == curve
    assert geometry.holds_curve(record, curve) and geometry.holds_curve(older, curve)
    assert not geometry.holds_curve(dict(record, coefficients={"A5": -0.1, "A4": 0.26}), curve)
    assert not geometry.holds_curve(dict(record, coefficients={"x": 1.0}), curve)


def test_the_history_of_an_older_journal_has_the_named_columns():
    pytest.importorskip("pandas")
    records = [{"i": 1, "status": "ok", "reason": "", "QF": 0.2, "coefficients":
                {"5": -0.1, "4": 0.25, "3": 0.0}},
               {"i": 2, "status": "ok", "reason": "", "QF": 0.1, "coefficients":
                {"A5": -0.09, "A4": 0.24, "A3": 0.01}}]
    frame = evaluations_frame(records, "QF1")
    assert [c for c in frame.columns if c.startswith("A")] == ["A5", "A4", "A3"]
    assert frame["A5"].tolist() == [-0.1, -0.09] and frame.attrs["units"]["A5"] == "-"


def test_a_study_written_with_the_older_keys_resumes_without_simulating(tmp_path, fake):
    path = study_file(tmp_path, i_lim=3)
    first = run_study(load_study(path), progress=False)
    out = tmp_path / "out"
    # the files as an earlier tcsim wrote them: coefficients under "5", "4", "3"
    def older(coefficients):
        return {k[1:]: a for k, a in coefficients.items()}
    for run_json in out.rglob("run.json"):
        info = json.loads(run_json.read_text())
        run_json.write_text(json.dumps(dict(info, coefficients=older(info["coefficients"]))))
    journal = out / "evaluations.jsonl"
    lines = [json.loads(line) for line in journal.read_text().splitlines()]
    journal.write_text("".join(json.dumps(dict(r, coefficients=older(r["coefficients"]))) + "\n"
                               for r in lines))
    calls = fake.calls
    again = run_study(load_study(path), progress=False)
    assert fake.calls == calls                    # every run and evaluation reused
    assert again["coefficients"] == first["coefficients"] and list(again["coefficients"])[0] == "A5"
