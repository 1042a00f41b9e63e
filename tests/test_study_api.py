"""The Python API: tcsim.load_study(name, **overrides).run() without files, StudyResult, the
figures, SimulationResult.save/load at full precision with units; tcsim/study without import
circles."""

import ast
import json
from pathlib import Path

import numpy as np
import pytest

import tcsim
from tcsim import timeseries
from tcsim.simulate import SimulationResult

PACKAGE = Path(tcsim.__file__).parent


def test_one_optimization_in_memory_writes_nothing(tmp_path, monkeypatch, fake):
    monkeypatch.chdir(tmp_path)
    study = tcsim.load_study("smoke", optimizer={"i_lim": 5})
    assert study.data["optimizer"]["i_lim"] == 5 and study.data["route"]["l0"] == 30.0
    lines = []
    result = study.run(progress=lines.append)
    assert list(tmp_path.iterdir()) == []  # nothing written anywhere
    assert result.out_dir is None and any("done" in line for line in lines)
    assert result.QF <= result.QF_initial and result.QF_parabola > 0
    assert list(result.coefficients) == ["A5", "A4", "A3"]  # the paper's names, as in the files
    a = result.coefficients  # IDZ=1: the curve meets k(l0) = 1/R, sum j (j - 1) A_j = 1
    assert 20 * a["A5"] + 12 * a["A4"] + 6 * a["A3"] == pytest.approx(1.0, abs=1e-12)
    assert result.curve.coefficients == {5: a["A5"], 4: a["A4"], 3: a["A3"]}
    assert result.curve.l0 == 30.0
    assert list(result.history.columns[result.history.columns.str.match(r"A\d")]) == list(a)
    assert 1 <= len({r["i"] for r in result.evaluations}) == len(result.evaluations)
    assert result.evaluations[0]["QF"] == result.QF_initial
    # the same study into a folder: the same numbers
    on_disk = tcsim.load_study("smoke", optimizer={"i_lim": 5}).run(out_dir=tmp_path / "out")
    assert on_disk.QF == result.QF and on_disk.coefficients == result.coefficients
    saved = json.loads((tmp_path / "out" / "best.json").read_text())
    assert saved["QF"] == result.QF and saved["coefficients"] == result.coefficients
    journal = [json.loads(line) for line in open(tmp_path / "out" / "evaluations.jsonl")]
    assert all(list(r["coefficients"]) == ["A5", "A4", "A3"] for r in journal)


def test_figures_have_titles_marks_and_units(monkeypatch, fake):
    result = tcsim.load_study("smoke", optimizer={"i_lim": 2}).run()
    figures = result.figures()
    assert {"curvature", "body_displacement", "qf_evaluations", "qf_distance"} <= set(figures)
    ax = figures["body_displacement"].axes[0]
    assert ax.get_title() == "smoke: QF1, R = 1200 m, H = 75 mm, v = 87.33 km/h"
    assert "[mm]" in ax.get_ylabel()
    info, ts = result.runs["best"]
    optimum = next(line for line in ax.get_lines() if line.get_label() == "optimum")
    assert np.allclose(optimum.get_ydata(), 1e3 * ts["body_y"])  # metres drawn as millimetres
    # the TC's ends (dotted) at the route's TC: after the 15 m straight, 30 m long
    tc = sorted(line.get_xdata()[0] for line in ax.get_lines() if line.get_linestyle() == ":")
    assert tc == pytest.approx([15.0, 45.0])
    assert figures["qf_evaluations"].axes[0].get_ylabel() == "QF1 (penalized) [m/s^3]"
    assert figures["qf_distance"].axes[0].get_ylabel() == "QF1 up to s [m/s^3]"


def test_simulation_result_saved_and_loaded_bit_for_bit_with_units(tmp_path):
    t = np.linspace(0.0, 1.0, 7)
    series = {"t": t, "s": 10.0 + 25.0 * t / 3.0, "body_y": 1e-3 * np.sin(t) / 3.0,
              "body_jy_felt": np.exp(t) / 7.0, "Q1L": 5.9e4 + t / 3.0, "spin_2R": t * 1e-17}
    summary = {"status": "ok", "reason": "", "QF1": 1 / 3}
    SimulationResult("ok", "", series, summary).save(tmp_path)
    assert timeseries.units(tmp_path / "timeseries.csv") == {
        "t": "s", "s": "m", "body_y": "m", "body_jy_felt": "m/s^3", "Q1L": "N", "spin_2R": "1/m"}
    loaded = SimulationResult.load(tmp_path)
    assert loaded.status == "ok" and loaded.summary["QF1"] == 1 / 3
    for name, values in series.items():
        assert np.array_equal(loaded.timeseries[name], values), name


def test_every_simulated_column_has_a_unit():
    """The columns named in tcsim.simulate's docstring all have a unit."""
    columns = ["t", "s", "v", "body_y", "body_vy", "body_ay", "body_jy", "body_y_plan",
               "body_ay_plan", "body_jy_plan", "body_ay_felt", "body_jy_felt", "body_z",
               "body_roll", "ws1_y", "ws2_z", "ws1_ay", "ws2_spin", "Q1L", "Y2R", "xi_1L",
               "eta_2R", "spin_1R", "gamma_2L", "gamma_max_1L", "ncontacts_1L", "dy_2L",
               "speed_force", "rail_z_1L", "track_y_2"]
    assert all(timeseries.unit(c) != "?" for c in columns)


def _module_imports(path: Path) -> set:
    """tcsim.study modules imported at a module's top level."""
    names = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.module == "tcsim.study":
                names |= {f"tcsim.study.{a.name}" for a in node.names}
            elif node.module.startswith("tcsim.study."):
                names.add(node.module)
        elif isinstance(node, ast.Import):
            names |= {a.name for a in node.names if a.name.startswith("tcsim.study.")}
    return names


def test_tcsim_study_has_no_import_circle():
    modules = {f"tcsim.study.{p.stem}": p for p in (PACKAGE / "study").glob("*.py")
               if p.stem not in ("__init__", "__main__")}
    graph = {m: _module_imports(p) & set(modules) for m, p in modules.items()}

    def visit(module, path):
        assert module not in path, " -> ".join([*path, module])
        for other in graph[module]:
            visit(other, (*path, module))

    for module in graph:
        visit(module, ())
    assert "tcsim.study.folder" in graph["tcsim.study.plots"]  # the checks above ran


def test_top_level_exports():
    assert tcsim.load_study("route01").l0 == pytest.approx(48.73, abs=0.005)
    for name in tcsim.__all__:
        assert getattr(tcsim, name) is not None


def test_a_moved_result_folder_still_reports_and_names_its_models(tmp_path, fake):
    from tcsim.model.parameters import load_track, load_vehicle
    from tcsim.study.cli import main
    from tcsim.study.folder import model_file
    first = tmp_path / "first"
    tcsim.load_study("smoke", optimizer={"i_lim": 2}).run(out_dir=first)
    moved = tmp_path / "elsewhere" / "moved"
    moved.parent.mkdir()
    first.rename(moved)
    for path in moved.rglob("*.json"):
        assert str(tmp_path) not in path.read_text(), path  # no absolute path inside
    for png in (moved / "figures").glob("*.png"):
        png.unlink()
    assert main(["report", str(moved)]) == 0
    assert (moved / "figures" / "body_displacement.png").exists()
    info = json.loads((moved / "runs" / "best" / "run.json").read_text())
    vehicle = model_file(moved / "runs" / "best", info, "vehicle")
    assert vehicle == (moved / "models" / "vehicle.yaml").resolve()
    assert load_vehicle(vehicle).semi_wheelbase == 3.16  # Table 1's a
    assert not load_track(model_file(moved / "runs" / "best", info, "track")).rigid
    again = tcsim.load_study(moved / "resolved.yaml")  # the resolved study loads as it is
    assert again.l0 == 30.0 and again.vehicle_path == vehicle
