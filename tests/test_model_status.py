"""A run ends with a status and a reason, never an exception; files are written."""

import json
import re

import numpy as np
import pytest

from tcsim import timeseries
from tcsim.geometry import Route, standard_curve
from tcsim.model.parameters import builtin
from tcsim.simulate import SimulationResult, SimulationSettings, simulate

ROUTE = Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73), straight_length=10.0,
              arc_length=40.0)
VEHICLE, TRACK = builtin("vehicle", "freight_2axle"), builtin("track", "flexible_discrete")


@pytest.mark.slow
def test_flange_climb_criterion_stops_the_run():
    # at 130 km/h the outer (right) wheels lean on their rails: Y/Q about 0.03-0.05 > 0.02
    # (which of them first holds it over 2 m depends on the phase of the car's hunting)
    r = simulate(ROUTE, VEHICLE, TRACK, 130.21 / 3.6, settings=dict(nadal_limit=0.02))
    assert r.status == "derailed"
    assert re.search(r"flange climb on wheel [12]R:", r.reason), r.reason
    assert r.summary["simulated_time"] < 0.9 * (ROUTE.qf_stretch[1] - 4.16) / (130.21 / 3.6)
    assert r.summary["QF1"] is None


@pytest.mark.slow
def test_lateral_limit_and_wheel_lift():
    r = simulate(ROUTE, VEHICLE, TRACK, 20.0, settings=dict(disturbance=0.004, lateral_limit=0.002))
    assert r.status == "derailed" and "lateral limit on wheel 1" in r.reason
    assert r.summary["simulated_time"] < 0.01
    r = simulate(ROUTE, VEHICLE, TRACK, 130.21 / 3.6, settings=dict(lift_fraction=0.95))
    assert r.status == "derailed" and "wheel lift on wheel" in r.reason


@pytest.mark.slow
def test_unstable_solver_is_a_failure_not_an_exception():
    r = simulate(ROUTE, VEHICLE, TRACK, 20.0,
                 settings=dict(solver="ExplicitEuler", adaptive=False, max_step=5e-3, end_s=30.0))
    # whichever the blow-up trips first: non-finite numbers, the solver, or a wheel beside its rail
    assert r.status in ("failed", "derailed")
    assert any(word in r.reason for word in ("non-finite", "solver", "lateral limit"))


@pytest.mark.slow
def test_files_written(tmp_path):
    r = simulate(ROUTE, VEHICLE, TRACK, 20.0, out_dir=tmp_path,
                 settings=SimulationSettings(end_s=8.0, write_solution=True))
    assert r.status == "ok", r.reason
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("status", "reason", "simulated_time", "wall_time", "QF1", "QF2", "settings"):
        assert key in summary
    assert summary["settings"]["write_solution"] is True
    data = timeseries.read(tmp_path / "timeseries.csv")
    for column in ("t", "s", "v", "body_y", "body_vy", "body_ay", "body_jy", "body_ay_felt",
                   "body_jy_felt", "ws1_y", "ws2_y", "ws1_ay", "ws2_ay", "Q1L", "Q1R", "Q2L",
                   "Q2R", "Y1L", "Y1R", "Y2L", "Y2R", "xi_1L", "eta_2R", "gamma_1L"):
        assert column in data
    units = timeseries.units(tmp_path / "timeseries.csv")
    assert set(units) == set(r.timeseries) and "?" not in units.values()
    assert (units["body_y"], units["body_jy_felt"], units["Q1L"]) == ("m", "m/s^3", "N")
    loaded = SimulationResult.load(tmp_path)  # the run read back, bit for bit
    assert loaded.status == "ok" and loaded.summary == summary
    assert all(np.array_equal(loaded.timeseries[c], r.timeseries[c]) for c in r.timeseries)
    dt = np.diff(data["t"])
    assert np.allclose(dt, r.summary["settings"]["sampling_period"])
    assert (tmp_path / "solution.sol").stat().st_size > 0
    assert not list(tmp_path.glob("*.part"))  # written under a temporary name, then renamed


def test_settings_are_validated():
    with pytest.raises(ValueError, match="solver"):
        SimulationSettings(solver="Newmark")
    with pytest.raises(ValueError, match="unknown"):
        SimulationSettings.from_dict({"tolerance": 1e-6})
    with pytest.raises(ValueError, match="sampling_period"):
        SimulationSettings(sampling_period=0)


def test_a_scenario_runs_as_its_parts_do():
    """simulate(Scenario(...)) and simulate(route, vehicle, track, speed, settings): one run,
    the same numbers to the last bit; a Scenario with a part given again is refused."""
    import tcsim
    from tcsim.config import ArgumentError
    from tcsim.units import ms
    settings = dict(end_s=ROUTE.tc_start + 3.0)
    parts = simulate(ROUTE, VEHICLE, TRACK, ms(87.33), settings=settings)
    scenario = tcsim.Scenario(ROUTE, VEHICLE, TRACK, ms(87.33), settings)
    whole = simulate(scenario)
    assert parts.status == whole.status == "ok", parts.reason
    assert parts.timeseries.keys() == whole.timeseries.keys()
    for column, values in parts.timeseries.items():
        assert np.array_equal(values, whole.timeseries[column], equal_nan=True), column
    with pytest.raises(ArgumentError, match="simulate: speed: a Scenario holds it"):
        simulate(scenario, speed=10.0)
    with pytest.raises(ArgumentError, match="simulate: track: missing"):
        simulate(ROUTE, VEHICLE)
