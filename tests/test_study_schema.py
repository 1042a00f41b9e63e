"""Study files: defaults, extends, the shipped studies, and bad input -> FILE: KEY: REASON and
exit code 2 (never a traceback)."""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tcsim.study.cli import main
from tcsim.study.schema import MultiStudy, StudyError, load_study

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.fixture
def base(tmp_path):
    write(tmp_path, "base.yaml", f"""
        route: {{R: 1200.0, cant_mm: 75, a_lim: 0.0, degree: 5}}
        vehicle: {STUDIES.parent / 'vehicle_models' / 'freight_2axle.yaml'}
        track: {STUDIES.parent / 'track_models' / 'flexible_discrete.yaml'}
        """)
    return tmp_path


def validate(path):
    """exit code, stdout, stderr of ``python -m tcsim.study validate PATH``."""
    p = subprocess.run([sys.executable, "-m", "tcsim.study", "validate", str(path)],
                       capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


def test_route1_from_the_base_has_the_papers_numbers():
    study = load_study(STUDIES / "route01.yaml")
    assert study.speed * 3.6 == pytest.approx(87.33)
    assert study.l0 == pytest.approx(48.73, abs=0.005)           # section 5.1
    assert study.initial.coefficients == {5: -0.1, 4: 0.25, 3: 0.0}  # Bloss (4.1)
    assert study.data["optimizer"]["i_lim"] == 100
    assert study.parabola().l0 == pytest.approx(48.73 / 1.5, abs=0.005)
    assert load_study(STUDIES / "route03.yaml").l0 == pytest.approx(29.24, abs=0.005)  # 5.2


def test_table2_holds_twelve_routes_with_both_criteria():
    multi = load_study(STUDIES / "table2.yaml")
    assert isinstance(multi, MultiStudy)
    pairs = {(s.name.split("_")[0], s.criterion) for s in multi.studies}
    assert pairs == {(f"route{n:02d}", c) for n in range(1, 13) for c in ("QF1", "QF2")}
    assert {s.route_data["degree"] for s in multi.studies} == {5, 7, 9}
    # Routes 4, 8, 12: the paper's 130.21 km/h against the formula's 124.12 km/h
    assert len(multi.warnings) == 3 and all("124.12" in w[2] for w in multi.warnings)


def test_smoke_study_is_short():
    study = load_study(STUDIES / "smoke.yaml")
    assert study.data["optimizer"]["i_lim"] <= 10
    assert study.route(study.initial).length < 100.0


def test_speed_formula_disagreement_warns_with_both_numbers(base):
    path = write(base, "s.yaml", """
        extends: base.yaml
        route: {R: 2000.0, cant_mm: 45, a_lim: 0.3, speed_kmh: 130.21}
        """)
    study = load_study(path)
    (file, key, message), = study.warnings
    assert key == "route.speed_kmh" and "130.21" in message and "124.12" in message
    assert load_study(write(base, "t.yaml", "extends: base.yaml\nroute: {speed_kmh: 87.33}\n")).warnings == []


BAD = {
    "unknown key": ("route: {radius: 1200}\n", "route.radius", "unknown key"),
    "wrong type": ("route: {degree: five}\n", "route.degree", "expected a number"),
    "cant in mm where metres": ("route: {cant_mm: null, cant: 75}\n", "route.cant", "cant_mm: 75"),
    "cant_mm in metres": ("route: {cant_mm: 0.075}\n", "route.cant_mm", "cant: 0.075"),
    "both cants": ("route: {cant: 0.075}\n", "route.cant / route.cant_mm", "once"),
    "speed in km/h as m/s": ("route: {speed: 87.33}\n", "route.speed", "speed_kmh: 87.33"),
    "no free parameter": ("conditions: {idz: 2}\n", "route.degree / conditions.idz",
                          "no free parameter"),
    "parabola fails IDZ=2": ("route: {degree: 7, initial_curve: parabola}\nconditions: {idz: 2}\n",
                             "route.initial_curve", "IDZ=2"),
    "even degree standard": ("route: {degree: 6}\n", "route.initial_curve", "no single standard"),
    "missing vehicle": ("vehicle: nowhere.yaml\n", "vehicle", "no such file"),
    "f in mm/s": ("route: {f: 56}\n", "route.f", "0.056"),
    "bad criterion": ("objective: {criterion: QF3}\n", "objective.criterion", "not one of"),
    "bad powell option": ("optimizer: {powell: {tol: 1}}\n", "optimizer.powell.tol", "unknown key"),
    "unknown simulation setting": ("simulation: {stepsize: 0.001}\n", "simulation.stepsize",
                                   "unknown key"),
    "bad solver": ("simulation: {solver: RK4}\n", "simulation.solver", "not one of DOPRI5"),
    "simulation step in ms": ("simulation: {max_step: 2}\n", "simulation.max_step",
                              "outside the plausible range (0, 0.1] s"),
    "steps the wrong way round": ("simulation: {min_step: 0.01, max_step: 0.001}\n",
                                  "simulation", "min_step must not exceed max_step"),
    "misspelled key": ("route: {degre: 7}\n", "route.degre", "did you mean degree?"),
    "misspelled section": ("optimiser: {i_lim: 5}\n", "optimiser", "did you mean optimizer?"),
    "i_lim not integer": ("optimizer: {i_lim: 10.5}\n", "optimizer.i_lim", "integer"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_study_names_file_key_and_reason(base, case):
    text, key, reason = BAD[case]
    path = write(base, "bad.yaml", "extends: base.yaml\n" + text)
    with pytest.raises(StudyError) as info:
        load_study(path)
    problems = info.value.problems
    assert any(f == str(path) and k == key and reason in r for f, k, r in problems), problems


def test_a_problem_in_the_base_file_names_the_base_file(base):
    write(base, "middle.yaml", "extends: base.yaml\nroute: {R: 1.2}\n")
    path = write(base, "top.yaml", "extends: middle.yaml\nobjective: {criterion: QF2}\n")
    with pytest.raises(StudyError) as info:
        load_study(path)
    (file, key, reason), = info.value.problems
    assert file == str(base / "middle.yaml") and key == "route.R" and "metres" in reason


def test_extends_loops_and_missing_bases_are_reported(base):
    write(base, "a.yaml", "extends: b.yaml\n")
    write(base, "b.yaml", "extends: a.yaml\n")
    with pytest.raises(StudyError, match="circular"):
        load_study(base / "a.yaml")
    with pytest.raises(StudyError, match="no such study file"):
        load_study(write(base, "c.yaml", "extends: nothere.yaml\n"))


@pytest.mark.slow  # starts other processes
def test_cli_exit_code_2_and_message_without_traceback(base):
    bad = write(base, "bad.yaml", "extends: base.yaml\nroute: {cant_mm: null, cant: 75}\n")
    code, out, err = validate(bad)
    assert code == 2
    assert f"{bad}: route.cant: 75.0 is outside the plausible range" in err
    assert "Traceback" not in err
    broken = write(base, "broken.yaml", "route: [unclosed\n")
    code, _, err = validate(broken)
    assert code == 2 and "not valid YAML" in err and "Traceback" not in err
    code, _, err = validate(base / "missing.yaml")
    assert code == 2 and "no such study file" in err


def test_cli_validate_ok_prints_the_resolved_route(capsys):
    assert main(["validate", str(STUDIES / "route04.yaml")]) == 0
    out, err = capsys.readouterr()
    assert "l0 = 43.60 m" in out and "130.21 km/h" in out
    assert "warning:" in err and "124.12" in err


def test_every_problem_at_once_with_its_own_file(base):
    car = base / "car.yaml"
    car.write_text(f"extends: {STUDIES.parent / 'vehicle_models' / 'freight_2axle.yaml'}\n"
                   "body: {mass_kg: -3, colour: red}\nwheelset: {rolling_radius_mm: 460}\n")
    path = write(base, "bad.yaml", """
        extends: base.yaml
        vehicle: car.yaml
        route: {R: 1.2, degre: 7}
        objective: {criterion: QF3}
        """)
    with pytest.raises(StudyError) as info:
        load_study(path)
    found = {(Path(f).name, k) for f, k, _ in info.value.problems}
    assert found == {("bad.yaml", "route.R"), ("bad.yaml", "route.degre"),
                     ("bad.yaml", "objective.criterion"), ("car.yaml", "body.mass_kg"),
                     ("car.yaml", "body.colour"), ("car.yaml", "wheelset.rolling_radius_mm")}
    reasons = {k: r for _, k, r in info.value.problems}
    assert "did you mean rolling_radius_m?" in reasons["wheelset.rolling_radius_mm"]
    assert "[1000, 120000] kg" in reasons["body.mass_kg"]


def test_cli_validate_resolved_prints_a_study_that_loads_as_it_is(tmp_path, capsys):
    assert main(["validate", "--resolved", "smoke"]) == 0
    out = capsys.readouterr().out
    (tmp_path / "resolved.yaml").write_text(out)
    again = load_study(tmp_path / "resolved.yaml")
    smoke = load_study("smoke")
    assert again.data["route"] == smoke.data["route"]
    assert again.data["simulation"] == smoke.data["simulation"]
    assert again.data["simulation"]["sampling_period"] == 2.5e-3  # every default filled
    assert again.vehicle_path == smoke.vehicle_path


def test_docs_keys_md_is_the_key_reference(capsys):
    """docs/keys.md is what `tcsim keys` prints (regenerate: tcsim keys > docs/keys.md)."""
    assert main(["keys"]) == 0
    printed = capsys.readouterr().out
    assert (STUDIES.parent / "docs" / "keys.md").read_text() == printed
    assert "| `route.cant_mm` | float | null | mm | [0, 200] |" in printed
    assert "| `body.mass_kg` | float | required | kg | [1000, 120000] |" in printed
    assert main(["keys", "track"]) == 0
    assert "vertical.stiffness_kN_per_m" in capsys.readouterr().out


def test_simulation_keys_are_the_simulation_settings_with_their_defaults():
    from dataclasses import fields

    from tcsim.simulate import SimulationSettings
    from tcsim.study.schema import SCHEMA
    table = SCHEMA["simulation"]
    assert list(table) == [f.name for f in fields(SimulationSettings)]
    assert all(table[f.name].default == f.default for f in fields(SimulationSettings))


def test_the_python_api_settings_are_checked_by_the_same_keys():
    from tcsim.objectives import ObjectiveSettings
    from tcsim.optimize import Conditions, PenaltySettings
    from tcsim.study.schema import SCHEMA
    with pytest.raises(ValueError, match=r"PenaltySettings: factor: 0.5 is outside the "
                       r"plausible range \[1, 1e\+06\]"):
        PenaltySettings(factor=0.5)
    with pytest.raises(ValueError, match="ObjectiveSettings: filter_order: expected an integer"):
        ObjectiveSettings(filter_order=2.5)
    with pytest.raises(ValueError, match="Conditions: max_ramp_slope: .* not per mille"):
        Conditions(max_ramp_slope=2.5)
    penalty, objective = SCHEMA["optimizer"]["penalty"], SCHEMA["objective"]
    assert PenaltySettings().tolerance == penalty["tolerance"].default == 0.02
    assert ObjectiveSettings().measure == objective["measure"].default == "felt"


def test_simulation_keys_are_simulation_settings_own():
    """docs/keys.md's simulation rows come from SIMULATION_KEYS, which SimulationSettings
    checks itself against (defaults from the dataclass, ranges from the table)."""
    from dataclasses import fields

    from tcsim.simulate import SIMULATION_KEYS, SimulationSettings
    from tcsim.study.schema import SCHEMA
    assert SCHEMA["simulation"] is SIMULATION_KEYS
    assert [f.name for f in fields(SimulationSettings)] == list(SIMULATION_KEYS)
    assert all(SIMULATION_KEYS[f.name].default == f.default for f in fields(SimulationSettings))
    with pytest.raises(ValueError, match="max_step: 0.5 is outside the plausible range"):
        SimulationSettings(max_step=0.5)  # the table's range, not a second check


def test_start_before_tc_may_be_null_as_its_key_says():
    """simulation.start_before_tc: null runs the whole straight (its key's text); the file and
    SimulationSettings take it alike."""
    from tcsim.simulate import SimulationSettings
    study = load_study("smoke", simulation={"start_before_tc": None})
    assert study.simulation.start_before_tc is None
    assert SimulationSettings(start_before_tc=None).start_before_tc is None
