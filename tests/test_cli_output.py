"""What the command line prints: -q only the result, progress lines by default, the notice
before the contact code compiles, a rerun's journal lines without a stale time left; the API's
progress argument."""

import logging

import pytest
from fakes import study_file

import tcsim
from tcsim import jit
from tcsim.study.cli import main


def test_quiet_run_prints_only_the_result(tmp_path, fake, capsys):
    path = study_file(tmp_path, i_lim=4)
    assert main(["run", str(path), "-q"]) == 0
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert len(lines) == 1 and lines[0].startswith("short: QF1 ") and "4 simulations" in lines[0]
    assert str(tmp_path / "out") in lines[0] and err == ""


def test_default_run_prints_progress_and_a_rerun_marks_the_journal(tmp_path, fake, capsys):
    path = study_file(tmp_path, i_lim=4)
    assert main(["run", str(path)]) == 0
    first = capsys.readouterr().out.splitlines()
    assert sum(" eval " in line for line in first) == 4
    assert sum(" left)" in line for line in first if " eval " in line) >= 2
    assert main(["run", str(path)]) == 0   # nothing new: every line from the journal
    again = [line for line in capsys.readouterr().out.splitlines() if " eval " in line]
    assert len(again) == 4 and all(line.endswith("simulations, reused)") for line in again)


def test_a_notice_comes_before_the_first_compilation(tmp_path, fake, monkeypatch):
    monkeypatch.setattr(jit, "compilation_pending", lambda: True)
    lines = []
    tcsim.load_study("smoke", optimizer={"i_lim": 2}).run(progress=lines.append)
    assert "compiling the wheel-rail contact code" in lines[0] and "about 20 s" in lines[0]


def test_the_api_prints_progress_by_default_and_keeps_quiet_when_asked(fake, capsys, caplog):
    tcsim.load_study("smoke", optimizer={"i_lim": 2}).run()
    assert "[smoke] done" in capsys.readouterr().out
    with caplog.at_level(logging.INFO, logger="tcsim.study"):
        tcsim.load_study("smoke", optimizer={"i_lim": 2}).run(progress=False)
    assert capsys.readouterr().out == "" and not caplog.records
    with pytest.raises(TypeError, match="progress"):
        tcsim.load_study("smoke", optimizer={"i_lim": 2}).run(progress="yes")
