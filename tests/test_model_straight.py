"""Straight track, centred start in static equilibrium: nothing may move laterally, the wheels
roll freely (spin = v / r0) and the speed stays constant."""

import numpy as np
import pytest

from tcsim.geometry import Route, standard_curve
from tcsim.model.parameters import builtin, load_vehicle
from tcsim.simulate import simulate

pytestmark = pytest.mark.slow  # every test here simulates

VEHICLE = load_vehicle(builtin("vehicle", "freight_2axle"))
SPEED = 130.0 / 3.6


@pytest.fixture(scope="module")
def run():
    route = Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73), straight_length=60.0,
                  arc_length=10.0)
    return simulate(route, VEHICLE, builtin("track", "flexible_discrete"), SPEED,
                    settings=dict(end_s=55.0))


def test_runs_ok(run):
    assert run.status == "ok", run.reason
    assert run.summary["simulated_time"] == pytest.approx((55.0 - 4.16) / SPEED, rel=1e-6)
    assert run.summary["QF1"] is None  # the run stops before the QF stretch


def test_no_lateral_drift(run):
    ts = run.timeseries
    for name in ("body_y", "ws1_y", "ws2_y"):
        assert np.max(np.abs(ts[name])) < 1e-6, name
    assert np.max(np.abs(ts["body_ay_felt"])) < 1e-3
    assert np.max(np.abs(ts["Y1L"] - ts["Y1R"])) < 1.0  # symmetric lateral forces [N]


def test_free_rolling_spin(run):
    ts = run.timeseries
    for name in ("ws1_spin", "ws2_spin"):
        assert np.mean(ts[name]) == pytest.approx(SPEED / VEHICLE.rolling_radius, rel=1e-3)


def test_constant_speed(run):
    v = run.timeseries["v"]
    assert np.max(np.abs(v - SPEED)) < 1e-3 * SPEED
    s, t = run.timeseries["s"], run.timeseries["t"]
    assert np.max(np.abs(s - s[0] - SPEED * t)) < 0.01  # position on schedule within 1 cm


def test_start_before_the_tc_is_the_run_over_the_whole_straight():
    """The run that starts 3 m before the leading wheelset reaches the TC (the default) is in
    the state of the run over the whole straight when it gets there: the initial state is the
    exact steady state of the straight (Newton on every acceleration of the Exudyn system), so
    the car does not move on the straight. The step is held below DOPRI5's stability limit of
    the stiff lateral creep mode (about 0.63 ms), whose step-size noise would otherwise move the
    lateral track masses by a few nanometres."""
    route = Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73))
    at_tc = route.tc_start - VEHICLE.semi_wheelbase      # body centre when ws1 reaches the TC
    names = ("body_y", "body_z", "body_roll", "ws1_y", "ws1_z", "ws2_y", "ws2_z", "rail_z_1L",
             "rail_z_1R", "rail_z_2L", "rail_z_2R", "track_y_1", "track_y_2")
    states = []
    for start in (None, 3.0):
        r = simulate(route, VEHICLE, builtin("track", "flexible_discrete"), 87.33 / 3.6,
                     settings=dict(start_before_tc=start, end_s=at_tc + 0.01, max_step=0.5e-3))
        assert r.status == "ok", r.reason
        ts = r.timeseries
        states.append(np.array([np.interp(at_tc, ts["s"], ts[k]) for k in names]))
    assert r.summary["s_start"] == pytest.approx(at_tc - 3.0)
    assert np.max(np.abs(states[0] - states[1])) < 1e-9, dict(zip(names, states[0] - states[1]))


def test_the_first_stage_of_every_step_is_answered_from_the_last_one(run):
    """Dormand-Prince's seventh stage is the state the step ends in, which Exudyn evaluates
    again as the next step's first stage (and a retried step starts again from the state of
    the rejected try): at least one call per step is answered without a new evaluation."""
    s = run.summary
    assert s["steps"] <= s["contact_repeated"] < 0.25 * s["contact_evaluations"]


def test_a_repeated_state_gets_the_forces_of_its_own_evaluation():
    from tcsim.model.assembly import VehicleTrackSystem
    from tcsim.model.parameters import load_track

    route = Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73), straight_length=60.0,
                  arc_length=10.0)
    system = VehicleTrackSystem(route, VEHICLE, load_track(builtin("track", "flexible_discrete")),
                                SPEED, 30.0)
    call = system._force_user_function
    q_a = (system.q0 - system.qref).tolist()
    v_a = system.v0.tolist()
    q_b = list(q_a)
    q_b[7] += 1e-3                                   # leading wheelset 1 mm to the left
    direct_a = system.evaluate(0.1, system.q0, system.v0).tolist()
    n0 = system.evaluations
    first = call(None, 0.1, 0, q_a, v_a)
    assert call(None, 0.1, 0, list(q_a), list(v_a)) == first    # the step's next first stage
    assert system.evaluations == n0 + 1 and system.repeated == 1
    lateral = call(None, 0.1, 0, q_b, v_a)
    assert abs(lateral[7] - first[7]) > 1e3           # a new evaluation, not a copy [N]
    assert call(None, 0.1, 0, q_a, v_a) == first      # a retried step's first stage
    assert call(None, 0.2, 0, q_a, v_a) != first      # another time is another call
    v_b = list(v_a)
    v_b[7] += 0.01                                   # the same place, moving sideways
    assert call(None, 0.1, 0, q_a, v_b) != first
    assert system.evaluations == n0 + 4 and system.repeated == 2
    np.testing.assert_allclose(first, direct_a, rtol=1e-9, atol=1e-6)
