"""compare: curves under several set-ups, each run read with every jerk measure."""

import csv

import pytest
from fakes import StepJerk, study_file, use_simulator

from tcsim.study.cli import main


@pytest.fixture
def step(monkeypatch):
    return use_simulator(monkeypatch, StepJerk())


def test_every_measure_and_the_tc_share(tmp_path, step, capsys, monkeypatch):
    path = study_file(tmp_path)                     # TC 30 m, arc 20 m: QF stretch 50 m
    out = tmp_path / "table.csv"
    bloss = "bloss:A5=-0.1;A4=0.25;A3=0"            # the standard curve, given by hand
    args = ["compare", str(path), "--curve", "initial", "--curve", bloss, "--curve", "parabola",
            "--out", str(out)]
    before = set(tmp_path.rglob("*"))
    monkeypatch.chdir(tmp_path)
    assert main(args) == 0
    lines = capsys.readouterr().out.splitlines()   # not a terminal: a line per run, counted
    assert [line.split("  (")[1][:17] for line in lines if " curve: ok" in line] == [
        "1/3 simulations i", "2/3 simulations i", "3/3 simulations i"]
    units_file = tmp_path / "table_units.csv"               # the table, its units, nothing else
    assert set(tmp_path.rglob("*")) - before == {out, units_file}
    units = dict(line.split(",") for line in units_file.read_text().splitlines()[1:])
    assert list(units) == next(csv.reader(open(out)))       # every column
    assert units["QF1_felt"] == "m/s^3" and units["l0"] == "m" and units["wall_time"] == "s"
    assert units["TC_share_QF1_felt"] == "-" and units["ws2_arc_amplitude_mm"] == "mm"
    rows = list(csv.DictReader(open(out)))
    assert [r["curve"] for r in rows] == ["initial", "bloss", "parabola"]
    for row in rows:
        l0 = float(row["l0"])
        steady = (1.5 * l0 + 0.5 * 20) / (l0 + 20)             # the low-passed felt QF1
        assert float(row["QF1_felt_lowpass"]) == pytest.approx(steady, rel=0.01)
        assert float(row["QF1_felt"]) > 1.1 * steady            # the ripple counts unfiltered
        assert float(row["QF2_felt"]) == pytest.approx(3.5, rel=1e-3)
        assert float(row["QF1_relative"]) == pytest.approx(2.0, rel=1e-12)
        assert float(row["QF2_plan"]) == pytest.approx(3.0, rel=1e-12)
        assert float(row["ws2_arc_amplitude_mm"]) == pytest.approx(2.0, rel=1e-3)
    # the ripple is the same on TC and arc: share = (1.5 + r) l0 / ((1.5 + r) l0 + (0.5 + r) 20)
    # with r the ripple's mean |.| excess; bounded by the steady value and l0 / 50
    share = float(rows[0]["TC_share_QF1_felt"])
    assert 30 / 50 < share < 1.5 * 30 / (1.5 * 30 + 0.5 * 20)
    # with --keep-runs the runs are kept there, and a rerun reuses every one
    kept = tmp_path / "kept"
    assert main(args + ["--keep-runs", str(kept)]) == 0
    assert {p.name for p in (kept / "short").iterdir()} == {"initial", "bloss", "parabola"}
    calls = step.calls
    assert main(args + ["--keep-runs", str(kept)]) == 0 and step.calls == calls
    assert "| bloss |" in capsys.readouterr().out


@pytest.mark.parametrize("curve, message", [
    ("A7=1", "A_7 is outside 3..5"),
    ("cubic", "expected initial, parabola, best"),
    ("A5=1e", "A5 = '1e' is not a number"),
    ("A5=-0.1;A5=-0.1;A4=0.25", "A5 is given twice"),
    ("A5=2;A4=0;A3=0", "not normalized"),
    ("..:A5=-0.1;A4=0.25;A3=0", "a curve's name"),
    ("best", "run the study first"),
])
def test_a_bad_curve_is_exit_2_before_any_simulation(tmp_path, step, capsys, curve, message):
    path = study_file(tmp_path)
    assert main(["compare", str(path), "--curve", "initial", "--curve", curve]) == 2
    assert message in capsys.readouterr().err and step.calls == 0


def test_a_bad_lowpass_is_exit_2(tmp_path, step, capsys):
    path = study_file(tmp_path)
    assert main(["compare", str(path), "--lowpass-hz", "300"]) == 2
    assert "Nyquist frequency 200 Hz" in capsys.readouterr().err and step.calls == 0
    with pytest.raises(SystemExit) as exit_:
        main(["compare", str(path), "--lowpass-hz", "0"])
    assert exit_.value.code == 2


def test_a_curve_of_a_multi_case_study_counts_a_simulation_per_case(tmp_path, step):
    from tcsim.study.compare import compare
    from tcsim.study.schema import load_study
    cases = "cases:\n  - {speed_kmh: 80}\n  - {speed_kmh: 95}\n"
    lines = []
    compare([load_study(study_file(tmp_path, extra=cases))], ["initial", "parabola"],
            progress=lines.append)
    counted = [line.rsplit("  (", 1)[1] for line in lines if " curve (v" in line]
    assert [c.split(" simulations")[0] for c in counted] == ["1/4", "2/4", "3/4", "4/4"]
