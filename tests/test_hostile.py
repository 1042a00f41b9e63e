"""A hostile user, round two (issue 25): names that are paths, damaged or foreign result files,
wrong arguments of the Python API. Each ends in one message naming the file or the argument,
exit code 2 from the command line or the package's documented error from the API, and leaves
every file as it was."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from fakes import FakeSimulation, study_file, use_simulator

import tcsim
from tcsim.atomic import ResultFileError
from tcsim.config import ArgumentError
from tcsim.study.cli import main
from tcsim.study.errors import StudyError
from tcsim.study.schema import load_study

CASES = "cases: [{speed_kmh: 80}, {speed_kmh: 90}]\n"


def snapshot(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


# -- 1. names that become path components ---------------------------------------------------

BAD_NAMES = ["../../escape", "/abs/olute", "a/b", "a\\\\b", "..", ".hidden", "-rf", "tab\\there",
             "nul\\0byte", "x" * 101, " lead", "trail "]


@pytest.mark.parametrize("name", BAD_NAMES)
@pytest.mark.parametrize("where", ["study", "case", "route"])
def test_a_name_that_is_a_path_is_refused_at_validation(tmp_path, capsys, name, where):
    quoted = f'"{name}"'
    if where == "study":
        extra, key = f"name: {quoted}\n", "name"
    elif where == "case":
        extra, key = f"cases: [{{speed_kmh: 80, name: {quoted}}}]\n", "cases[1].name"
    else:
        extra, key = f"studies: [{{name: {quoted}}}]\n", "studies[1].name"
    path = study_file(tmp_path, extra=extra)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: {key}: " in err and "it names a folder" in err and "Traceback" not in err
    assert "letters and digits" in err and not (tmp_path / "out").exists()
    with pytest.raises(StudyError, match="it names a folder"):
        load_study(path)


@pytest.mark.parametrize("extra, reason", [
    ("cases: [{speed_kmh: 80, name: Fast}, {speed_kmh: 90, name: fast}]", "upper and lower case"),
    ("cases: [{speed_kmh: 80, name: run.json}]", "run.json is the file beside"),
    ("studies: [{name: report.md}]", "is a file of the study's folder"),
    ("studies: [{name: R1}, {name: r1}]", "upper and lower case"),
])
def test_names_that_would_share_a_folder_or_a_file_are_refused(tmp_path, capsys, extra, reason):
    assert main(["validate", str(study_file(tmp_path, extra=extra + "\n"))]) == 2
    assert reason in capsys.readouterr().err


def test_a_file_stem_that_is_no_name_asks_for_a_name(tmp_path, capsys):
    path = study_file(tmp_path, name=".study.yaml")
    assert main(["validate", str(path)]) == 2
    assert "the study's name is its file's stem: give it a name:" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["route_01", "Étude 2", "v87.33", "a+b-c"])
def test_names_of_the_character_set_pass(tmp_path, name):
    assert load_study(study_file(tmp_path, extra=f'name: "{name}"\n')).name == name


# -- 3. damaged or foreign result files -------------------------------------------------------

@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished multi-case study folder (fake simulation, real figures)."""
    folder = tmp_path_factory.mktemp("finished")
    with pytest.MonkeyPatch.context() as mp:
        use_simulator(mp, FakeSimulation())
        assert main(["run", str(study_file(folder, i_lim=2, extra=CASES))]) == 0
    return folder


def _replace(text):
    return lambda old: text


def _json_edit(**changes):
    def edit(old):
        data = json.loads(old)
        for k, v in changes.items():
            if v is KeyError:
                data.pop(k)
            else:
                data[k] = v
        return json.dumps(data)
    return edit


def _line(n, text):
    def edit(old):
        lines = old.splitlines()
        lines[n] = text
        return "\n".join(lines) + "\n"
    return edit


DAMAGE = [
    ("best.json", _replace("[1, 2, 3]"), "not a result file (a JSON list"),
    ("best.json", _replace('{"name": "x"}'), "lacks the key 'criterion'"),
    ("best.json", _json_edit(QF=float("nan")), "holds a wrong value at 'QF': nan"),
    ("best.json", _json_edit(coefficients="A5=1"), "holds a wrong value at 'coefficients'"),
    ("best.json", _json_edit(l0=KeyError), "lacks the key 'l0'"),
    ("best.json", _json_edit(cases=[1, 2]), "its cases lack speed_kmh"),
    ("best.json", _replace('{"name": "sh'), "not a complete JSON file"),
    ("evaluations.jsonl", _line(0, "[1, 2]"), "record 1 is not an evaluation record (a JSON list"),
    ("evaluations.jsonl", _line(0, '{"i": 1}'), "it lacks params"),
    ("evaluations.jsonl", _line(0, "\xff\xfe"), "line 1 is not a JSON record"),
    ("evaluations.jsonl", lambda old: old.replace('"QF": ', '"QF": NaN, "x": ', 1),
     "its QF is nan, not a finite number"),
    ("evaluations.jsonl", lambda old: old.replace('"params": [', '"params": ["a", ', 1),
     "its params are not a list of finite numbers"),
    ("runs/initial/run.json", _replace("{"), "not a complete JSON file"),
    ("runs/initial/run.json", _replace('"run"'), "not a result file (a JSON str"),
    ("runs/initial/run.json", _json_edit(R="far"), "holds a wrong value at 'R'"),
    ("runs/initial/v90/timeseries.csv", lambda old: old[: len(old) // 2], "not a complete time series"),
    ("runs/initial/v90/timeseries.csv", lambda old: old.replace("0", "x"), "not a complete time series"),
    ("runs/initial/v90/timeseries.csv", _replace(""), "not a complete time series"),
    ("runs/initial/v90/timeseries.csv", _replace("a,b\n1,2\n"), "it lacks the columns t, s"),
    ("band.csv", lambda old: old.splitlines()[0] + "\n", "no rows"),
    ("band.csv", _replace("x,y\n1,2\n"), "no column curve"),
    ("band.csv", lambda old: old.replace(",ok,", ",ok,nan,", 1), "line 2 is cut short, too long"),
]


@pytest.mark.parametrize("name, damage, message", DAMAGE,
                         ids=[f"{n}-{k}" for k, (n, _, _) in enumerate(DAMAGE)])
def test_report_on_a_damaged_file_names_it_and_overwrites_nothing(tmp_path, finished, capsys,
                                                                  name, damage, message):
    out = tmp_path / "out"
    shutil.copytree(finished / "out", out)
    # a multi-route folder too: the damaged route is read before any route is redrawn
    multi = tmp_path / "multi"
    for route in ("a", "b"):
        shutil.copytree(finished / "out", multi / route)
        best = multi / route / "best.json"
        best.write_text(json.dumps(dict(json.loads(best.read_text()), name=route)))
    for folder in (out, multi / "b"):
        path = folder / name
        path.write_text(damage(path.read_text()))
    for folder, named in ((out, out / name), (multi, multi / "b" / name)):
        before = snapshot(folder)
        capsys.readouterr()
        assert main(["report", str(folder)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and "Traceback" not in err
        assert str(named) in err or str(named.parent) in err, err
        assert message in err, err
        assert snapshot(folder) == before  # nothing overwritten


def test_simulation_result_load_names_the_damaged_file(finished, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(finished / "out" / "runs" / "best" / "v80", run)
    assert tcsim.SimulationResult.load(run).status == "ok"
    (run / "timeseries.csv").write_text("t,s\n0,1\n2\n")
    with pytest.raises(ResultFileError, match=f"{run / 'timeseries.csv'}: not a complete"):
        tcsim.SimulationResult.load(run)
    (run / "summary.json").write_text("[]")
    with pytest.raises(ResultFileError, match="summary.json: not a run's summary"):
        tcsim.SimulationResult.load(run)


@pytest.mark.parametrize("folder, says", [("", "runs/best/v80"), ("runs/best", "runs/best/v80"),
                                          ("models", "a run folder holds summary.json")])
def test_simulation_result_load_of_a_folder_without_a_run_says_where_runs_are(finished, folder,
                                                                              says):
    with pytest.raises(FileNotFoundError, match="not a run folder") as info:
        tcsim.SimulationResult.load(finished / "out" / folder)
    assert says in str(info.value)


@pytest.mark.parametrize("file", ["runs/best/v80/timeseries.csv", "best.json", "resolved.yaml"])
def test_view_of_a_file_that_is_no_solution_file_is_refused(finished, capsys, file):
    assert main(["view", str(finished / "out" / file)]) == 2
    assert "not an Exudyn solution file" in capsys.readouterr().err


# -- 4. the Python API's arguments -------------------------------------------------------------

@pytest.mark.parametrize("source", [42, None, 3.5, b"smoke", ["smoke"], object()])
def test_load_study_of_no_study_names_the_argument(source):
    with pytest.raises(ArgumentError, match="load_study: source: expected a study file") as info:
        load_study(source)
    assert isinstance(info.value, TypeError) and isinstance(info.value, tcsim.StudyError.__mro__[1])


@pytest.mark.parametrize("overrides, key", [
    ({"optimizer": {"i_lim": {1, 2}}}, "optimizer.i_lim"),
    ({"route": {"R": object()}}, "route.R"),
    ({"cases": [{"speed_kmh": 1j}]}, "cases[1].speed_kmh"),
    ({"route": {"R": b"1200"}}, "route.R"),
])
def test_overrides_of_no_study_value_name_the_key(overrides, key):
    with pytest.raises(ArgumentError, match=f"load_study: {key.replace('[', '.').replace(']', '') if False else ''}") as info:
        load_study("smoke", **overrides)
    assert f": {key}: " in str(info.value)


def test_numpy_values_paths_and_tuples_are_plain_values(tmp_path):
    study = load_study("smoke", optimizer={"i_lim": np.int64(3)},
                       route={"R": np.float32(1200.0), "arc_length": np.array(80.0)},
                       output=tmp_path / "o", cases=({"speed_kmh": np.float64(80.0)},))
    assert study.data["optimizer"]["i_lim"] == 3 and study.route_data["R"] == 1200.0
    assert study.output == tmp_path / "o"
    same = load_study({"extends": "smoke", "output": tmp_path / "o"})
    assert same.output == tmp_path / "o"


@pytest.mark.parametrize("kwargs, argument", [
    ({"out_dir": 123}, "out_dir"), ({"out_dir": "a\0b"}, "out_dir"), ({"workers": "2"}, "workers"),
    ({"workers": 0}, "workers"), ({"workers": 2.0}, "workers"), ({"workers": True}, "workers"),
    ({"workers": 10**6}, "workers"), ({"progress": "print"}, "progress"),
    ({"max_evals": 0}, "max_evals"), ({"max_evals": 100001}, "max_evals"),
])
def test_run_with_a_wrong_argument_names_it_before_anything_runs(tmp_path, kwargs, argument,
                                                                  monkeypatch):
    study = load_study(study_file(tmp_path))
    use_simulator(monkeypatch, FakeSimulation())
    with pytest.raises(ArgumentError, match=f"tcsim.run: {argument}: expected"):
        study.run(**kwargs)
    assert not (tmp_path / "out").exists()


def test_load_study_output_of_the_wrong_type_is_named():
    with pytest.raises(ArgumentError, match="load_study: output: expected a folder"):
        load_study("smoke", output=5)


def test_simulation_result_load_of_no_folder_names_the_argument():
    with pytest.raises(ArgumentError, match="SimulationResult.load: folder"):
        tcsim.SimulationResult.load(None)


def test_max_evals_takes_the_range_of_optimizer_i_lim(tmp_path, monkeypatch):
    """tcsim.run's max_evals is the CLI's --max-evals and a study's i_lim: one range."""
    study = load_study(study_file(tmp_path))
    use_simulator(monkeypatch, FakeSimulation())
    with pytest.raises(ArgumentError, match=r"max_evals: expected an integer in \[1, 100000\]"):
        study.run(max_evals=100001)  # (it had the worker count's range, [1, 256])
