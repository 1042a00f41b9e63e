"""Built-in vehicle, track and study files by name, and file names relative to the file that
names them (not to the working directory)."""

import textwrap

import pytest

import tcsim
from tcsim import builtin
from tcsim.model.parameters import builtin as builtin_parameters
from tcsim.model.parameters import load_vehicle
from tcsim.study.cli import main
from tcsim.study.schema import StudyError, load_study


def test_builtin_names_list_the_shipped_files():
    assert {"freight_2axle", "variants/gauge_1440"} <= set(builtin.names("vehicle"))
    assert set(builtin.names("track")) == {"flexible_discrete", "flexible_massless",
                                           "flexible_massless_damped", "flexible_massless_spin",
                                           "rigid"}
    assert {"smoke", "base", "table2", "experiments/route01_rigid"} <= set(builtin.names("study"))
    with pytest.raises(ValueError, match="no built-in vehicle file 'tgv'.*freight_2axle"):
        builtin_parameters("vehicle", "tgv")


def test_a_study_by_name_from_another_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    study = load_study("smoke")
    assert study.name == "smoke" and study.l0 == 30.0
    assert study.vehicle_path == builtin.builtin_file("vehicle", "freight_2axle")
    assert study.track_path == builtin.builtin_file("track", "flexible_discrete")
    rigid = load_study("experiments/route01_rigid")  # extends ../route01.yaml, track: rigid.yaml
    assert rigid.track_path.name == "rigid.yaml" and rigid.l0 == pytest.approx(48.73, abs=0.005)


def test_paths_are_relative_to_the_file_that_names_them(tmp_path, monkeypatch):
    (tmp_path / "cars").mkdir()
    (tmp_path / "cars" / "heavy.yaml").write_text(
        "extends: ../base_car.yaml\nbody: {mass_kg: 40000}\n")
    (tmp_path / "base_car.yaml").write_text(
        builtin.builtin_file("vehicle", "freight_2axle").read_text())
    (tmp_path / "studies").mkdir()
    study_path = tmp_path / "studies" / "s.yaml"
    study_path.write_text(textwrap.dedent("""
        extends: smoke
        vehicle: ../cars/heavy.yaml
        track: rigid
        """))
    monkeypatch.chdir(tmp_path / "cars")  # the working directory plays no part
    study = load_study(study_path)
    assert study.vehicle_path == (tmp_path / "cars" / "heavy.yaml").resolve()
    assert load_vehicle(study.vehicle_path).body_mass == 40000.0
    assert study.track_path == builtin.builtin_file("track", "rigid")
    study_path.write_text("extends: smoke\nvehicle: heavy.yaml\n")
    with pytest.raises(StudyError, match="no such file 'heavy.yaml'.*built-in: freight_2axle"):
        load_study(study_path)


def test_command_line_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"tcsim {tcsim.__version__}"
