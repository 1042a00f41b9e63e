"""A hostile user, round two (issue 25): absurd or repeated command-line numbers, values derived
from valid inputs, paths and environment, resources (alias bombs, huge files, profiles).
Each ends in one message naming the option, file, line or key, and exit code 2."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fakes import study_file

from tcsim import jit
from tcsim.study import cli, runner
from tcsim.study.cli import main

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def fake(fake, monkeypatch):
    monkeypatch.setattr(runner.plots, "figures", lambda *args: {})  # no drawing: quick
    return fake


# -- 5. command-line numbers --------------------------------------------------------------------

ABSURD = [
    (["noise", "smoke", "--step", "inf"], "--step: expected a finite number, got inf"),
    (["noise", "smoke", "--step", "1e-300"], "outside the plausible range [1e-09, 0.1]"),
    (["noise", "smoke", "--step", "1e6"], "outside the plausible range [1e-09, 0.1]"),
    (["noise", "smoke", "--points", "100000"], "outside the plausible range [2, 1000]"),
    (["noise", "smoke", "--points", "1"], "outside the plausible range [2, 1000]"),
    (["stability", "smoke", "--out", "x", "--speed", "inf"], "expected a finite number"),
    (["stability", "smoke", "--out", "x", "--speed", "1e-9"], "range [10, 430] km/h"),
    (["stability", "smoke", "--out", "x", "--speed", "1e9"], "range [10, 430] km/h"),
    (["stability", "smoke", "--out", "x", "--speed", "0.5"], "range [10, 430] km/h"),
    (["stability", "smoke", "--out", "x", "--speed", "nan"], "expected a finite number"),
    (["compare", "smoke", "--speed", "2000"], "range [2, 430] km/h"),
    (["compare", "smoke", "--speed", "fast"], "expected a number, got 'fast'"),
    (["compare", "smoke", "--lowpass-hz", "0"], "range (0, 1000] Hz"),
    (["compare", "smoke", "--lowpass-hz", "nan"], "expected a finite number"),
    (["run", "smoke", "--workers", "0"], "range [1, 256]"),
    (["run", "smoke", "--workers", "1e9"], "range [1, 256]"),
    (["run", "smoke", "--workers", "2.5"], "expected an integer, got 2.5"),
    (["run", "smoke", "--max-evals", "1e12"], "range [1, 100000]"),
    (["run", "smoke", "--max-evals", "-3"], "range [1, 100000]"),
]


@pytest.mark.parametrize("argv, message", ABSURD, ids=[" ".join(a[2:]) for a, _ in ABSURD])
def test_an_absurd_number_is_refused_naming_its_range(capsys, argv, message):
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == 2 and message in err and "Traceback" not in err


@pytest.mark.parametrize("argv, message", [
    (["--speed", "inf"], "expected a finite number"), (["--speed", "1e9"], "[10, 430] km/h"),
    (["--speed", "100", "--length", "1e12"], "range (0, 10000] m"),
    (["--speed", "100", "--linear-step", "1e-9"], "range [0.1, 50] km/h"),
    (["--speed", "100", "--small-mm", "nan"], "expected a finite number"),
])
def test_python_m_tcsim_stability_numbers_have_ranges_too(capsys, argv, message):
    from tcsim.stability.__main__ import main as stability_main
    with pytest.raises(SystemExit) as info:
        stability_main([*argv, "--out", "x"])
    assert info.value.code == 2 and message in capsys.readouterr().err


def _many(option, n):
    return [x for k in range(n) for x in (option, f"{80 + k * 0.5:g}")]


@pytest.mark.parametrize("argv, message", [
    (["noise", "smoke", "--points", "26"], "--points (2 N + 1 evaluations): 26 is above the "
     "limit of 25; ask for it with --force"),
    (["noise", "smoke", "--step", "0.05", "--points", "25"], "reaches beyond 1"),
    (["compare", "smoke", *_many("--speed", 51)], "--speed values: 51 is above the limit of 50"),
    (["compare", "smoke", "smoke", "smoke", *_many("--speed", 40), "--curve", "initial",
      "--curve", "parabola"], "simulations (studies x curves x speeds): 240 is above the "
     "limit of 200"),
    (["stability", "smoke", "--out", "x", *_many("--speed", 51)], "51 is above the limit"),
])
def test_a_request_above_its_size_needs_force(capsys, fake, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and fake.calls == 0


def test_repeated_speeds_and_curves_are_merged_with_a_notice(tmp_path, fake, capsys):
    path = study_file(tmp_path)
    assert main(["compare", str(path), "--speed", "80", "--speed", "80.0", "--speed", "90",
                 "--curve", "initial", "--curve", "initial"]) == 0
    captured = capsys.readouterr()
    assert "notice: --speed 80 is given twice: run once" in captured.err
    assert "notice: --curve initial is given twice: run once" in captured.err
    assert fake.calls == 2 and captured.out.count("| initial |") == 2


def test_stability_merges_speeds_and_says_it_uses_the_study_s_own_vehicle(tmp_path, capsys,
                                                                        monkeypatch):
    import tcsim.stability
    seen = {}
    monkeypatch.setattr(tcsim.stability, "write_results",
                        lambda out, vehicle, track, speeds, **kw: seen.update(speeds=speeds))
    path = study_file(tmp_path, extra="cases: [{speed_kmh: 80, vehicle: variants/friction_0.2}]\n")
    assert main(["stability", str(path), "--out", str(tmp_path / "s"), "--speed", "100",
                 "--speed", "100", "--speed", "120"]) == 0
    err = capsys.readouterr().err
    assert seen["speeds"] == [100.0, 120.0] and "--speed 100 is given twice" in err
    assert "analyses the study's own vehicle (freight_2axle.yaml)" in err


# -- 6. values derived from valid inputs --------------------------------------------------------

@pytest.mark.parametrize("extra, key, message", [
    ("route: {R: 50000, speed_kmh: 87.33, l0: 30}\ncases: [{a_lim: 1.9}]", "cases[1].a_lim",
     "gives 1245 km/h"),
    ("route: {R: 90000, a_lim: 1.9, speed_kmh: null}", "route.a_lim",
     "the speed formula gives 1670 km/h"),
    ("route: {f: 0.001, l0: null}", "route.l0", "outside l0's plausible range"),
])
def test_a_derived_value_gets_the_range_of_a_given_one(tmp_path, capsys, extra, key, message):
    path = study_file(tmp_path, extra=extra + "\n")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f": {key}: " in err and message in err and "outside" in err


def test_a_case_repeating_another_s_running_condition_is_refused(tmp_path, capsys):
    path = study_file(tmp_path, extra="cases: [{speed_kmh: 80}, {speed_kmh: 80.0, name: again, "
                                      "weight: 2}]\n")
    assert main(["validate", str(path)]) == 2
    assert "cases[2]: the same running condition as the case v80" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["run", "smoke", "--out", ""], ["stability", "smoke", "--out", " "],
                                  ["compare", "smoke", "--out", ""]])
def test_an_empty_out_is_refused(capsys, argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2 and "got an empty one" in capsys.readouterr().err


@pytest.mark.parametrize("objective", ["{relative: true}", "{aggregate: max}"])
def test_keys_that_do_nothing_without_cases_say_so(tmp_path, capsys, objective):
    assert main(["validate", str(study_file(tmp_path, extra=f"objective: {objective}\n"))]) == 0
    assert "does nothing without cases:" in capsys.readouterr().err


def test_no_cant_and_no_unbalanced_acceleration_is_a_message_not_a_traceback(tmp_path, capsys):
    path = study_file(tmp_path, extra="route: {cant_mm: 0, speed_kmh: 30, l0: null}\n")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "route.l0" in err and "Traceback" not in err


# -- 7. paths and environment --------------------------------------------------------------------

def test_out_as_a_dangling_symlink_is_named_as_such(tmp_path, fake, capsys):
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "gone")
    assert main(["run", str(study_file(tmp_path, i_lim=2)), "--out", str(link)]) == 2
    err = capsys.readouterr().err
    assert "is a symbolic link to" in err and "which does not exist" in err and fake.calls == 0


def test_a_deleted_working_directory_is_named(tmp_path, monkeypatch, capsys):
    gone = tmp_path / "gone"
    gone.mkdir()
    monkeypatch.chdir(gone)
    gone.rmdir()
    assert main(["validate", "smoke"]) == 2
    assert "the working directory no longer exists" in capsys.readouterr().err


def test_simulate_into_a_finished_study_folder_is_refused(tmp_path, fake, capsys):
    path, out = study_file(tmp_path, i_lim=2), tmp_path / "out"
    assert main(["run", str(path)]) == 0
    before = sorted(p.relative_to(out) for p in out.rglob("*"))
    assert main(["simulate", str(path), "--out", str(out)]) == 2
    assert "holds a study's results (best.json, evaluations.jsonl" in capsys.readouterr().err
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == before
    assert main(["simulate", str(path), "--out", str(tmp_path / "sim")]) == 0
    assert (tmp_path / "sim" / "run.json").exists()


def test_a_run_into_a_folder_inside_another_study_s_results_is_refused(tmp_path, fake, capsys):
    path, out = study_file(tmp_path, i_lim=2), tmp_path / "out"
    assert main(["run", str(path)]) == 0
    assert main(["run", str(path), "--out", str(out / "runs" / "initial")]) == 2
    assert f"lies inside the result folder {out} of another study" in capsys.readouterr().err


@pytest.mark.skipif(not jit.ENABLED, reason="numba is not installed")
@pytest.mark.parametrize("cache, notice", [("", False), ("relative", True),
                                           ("/proc/no-such-folder", True), ("FILE", True)])
def test_an_unusable_cache_folder_falls_back_with_a_notice_never_into_the_package(
        tmp_path, cache, notice):
    if cache == "FILE":
        cache = str(tmp_path / "a-file")
        Path(cache).write_text("x")
    env = dict(os.environ, TCSIM_CACHE=cache, HOME=str(tmp_path / "home"))
    env.pop("TCSIM_NO_JIT", None)
    done = subprocess.run([sys.executable, "-c", "import tcsim.jit as j; print(j.CACHE_DIR)"],
                          env=env, cwd=tmp_path, capture_output=True, text=True)
    folder = Path(done.stdout.strip())
    assert done.returncode == 0 and folder.is_absolute()
    assert REPO / "tcsim" not in folder.parents and not (tmp_path / "numba").exists()
    assert ("is relative or cannot be written" in done.stderr) == notice
    if not notice:
        assert folder.is_relative_to(tmp_path / "home" / ".cache" / "tcsim")


# -- 8. resources -----------------------------------------------------------------------------

def _bomb(depth=9):
    text, previous = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n', "a"
    for k in "bcdefghij"[:depth - 1]:
        text += f"{k}: &{k} [" + ",".join([f"*{previous}"] * 9) + "]\n"
        previous = k
    return text + f"description: *{previous}\n"


def test_an_alias_bomb_is_refused_at_load_naming_the_line(tmp_path, capsys):
    path = tmp_path / "bomb.yaml"
    path.write_text(_bomb())
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert re.search(f"{re.escape(str(path))}: \\(file\\): line \\d+: ", err)
    assert "above the limit of 100000 values" in err
    assert len(err) < 500


@pytest.mark.parametrize("text, message", [
    ("description: " + "x" * (600 << 10) + "\n", "above the limit of 524288 bytes"),
    ("description: " + "[" * 50000 + "]" * 50000 + "\n", "nested too deeply"),
    ("cases: [&c {speed_kmh: 80}" + ", *c" * 10000 + "]\n", "10001 cases, above the limit"),
    ("route: {R: '" + "x" * 100000 + "'}\n", "... (100002 characters)"),
    ("route: {R: 1200\n  bad: [\n", "not valid YAML"),
], ids=["600 KiB", "deep", "10001 cases", "long value", "broken YAML"])
def test_oversized_input_is_refused_with_a_short_message(tmp_path, capsys, text, message):
    path = tmp_path / "big.yaml"
    path.write_text(f"extends: {REPO / 'studies' / 'smoke.yaml'}\n" + text)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err) < 800 and "Traceback" not in err


def _profile(tmp_path, damage):
    y = np.linspace(-60.0, 70.0, 40)
    rows = [[f"{float(a)!r}", f"{float(b)!r}"] for a, b in zip(y, 0.001 * y**2)]
    damage(rows)
    path = tmp_path / "rail.txt"
    path.write_text("".join(" ".join(r) + "\n" for r in rows))
    return path


@pytest.mark.parametrize("damage, message", [
    (lambda r: r.__setitem__(10, ["nan", "1.0"]), "line 11: the point (nan m"),
    (lambda r: r.__setitem__(10, [r[10][0], "inf"]), "line 11: the point"),
    (lambda r: r.insert(11, list(r[10])), "line 12: repeats the point of line 11"),
    (lambda r: r.__setitem__(slice(10, 12), [r[11], r[10]]), "line 12: the lateral coordinate turns back"),
])
def test_profile_points_are_checked_at_load_naming_file_and_line(tmp_path, capsys, damage,
                                                                 message):
    profile = _profile(tmp_path, damage)
    vehicle = tmp_path / "car.yaml"
    vehicle.write_text(f"extends: freight_2axle\ncontact: {{rail_profile: {profile.name}}}\n")
    path = study_file(tmp_path, extra=f"vehicle: {vehicle}\n")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{profile}: {message}" in err and "contact.rail_profile" in err


def test_the_limits_are_documented():
    text = (REPO / "README.md").read_text() + (REPO / "docs" / "hardening.md").read_text()
    for figure in (str(cli.LIMITS["--points"]), str(cli.LIMITS["--speed"]),
                   str(cli.LIMITS["simulations"]), "512 KiB", "100000", "10000", "143", "130"):
        assert figure in text, figure


@pytest.mark.parametrize("kind", ["folder", "fifo"])
def test_a_study_that_is_a_folder_or_a_pipe_is_named_without_waiting(tmp_path, capsys, kind):
    path = tmp_path / "study.yaml"
    path.mkdir() if kind == "folder" else os.mkfifo(path)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert ("is a folder, not a study file" if kind == "folder" else "is not a regular file") in err
