"""The massless track (track_models/flexible_massless.yaml): its quasi-static rails against
springs in series, its lateral element against the closed form of a Kelvin element in series
with Kalker's linear creep, and its equivalence with the paper's discrete track."""

import math
from pathlib import Path

import numpy as np
import pytest

import tcsim
from tcsim.config import ConfigError
from tcsim.contact.kalker import kalker_coefficients
from tcsim.model import wheel_rail as wr
from tcsim.model.assembly import VehicleTrackSystem
from tcsim.model.parameters import builtin, load_track, load_vehicle
from tcsim.stability import STRAIGHT_LENGTH, straight_route

SPEED = 87.33 / 3.6
ROOT = Path(__file__).resolve().parents[1]


def _system(track):
    return VehicleTrackSystem(straight_route(STRAIGHT_LENGTH),
                              load_vehicle(builtin("vehicle", "freight_2axle")),
                              load_track(builtin("track", track)), SPEED, 0.5 * STRAIGHT_LENGTH)


def test_the_massless_track_keeps_the_papers_stiffness_and_damping_and_refuses_masses():
    fast, paper = (load_track(builtin("track", n)) for n in ("flexible_massless",
                                                              "flexible_discrete"))
    assert fast.massless and not paper.massless
    for name in ("vertical_stiffness", "lateral_stiffness", "lateral_damping",
                 "vertical_damping"):
        assert getattr(fast, name) == getattr(paper, name)
    with pytest.raises(ConfigError, match="mass_kg"):
        load_track({"name": "x", "type": "massless",
                    "vertical": {"mass_kg": 200, "stiffness_kN_per_m": 7e4,
                                 "damping_kNs_per_m": 200},
                    "lateral": {"stiffness_kN_per_m": 2.5e4, "damping_kNs_per_m": 500}})


def test_static_rail_deflection_is_the_pad_spring_in_series_with_hertz():
    """Under the same static wheel load Q the rail spring k_t in series with Hertz lowers the
    axle by Q / k_t against the rigid track (the Hertz approach is Q's), as the discrete track's
    rail masses do in their static equilibrium."""
    rigid, fast, paper = (_system(n) for n in ("rigid", "flexible_massless",
                                                "flexible_discrete"))
    k_t = fast.track.vertical_stiffness
    Q = fast.static_wheel_loads[0]
    assert Q == pytest.approx(rigid.static_wheel_loads[0], rel=1e-6)
    assert fast.static_rail_deflection == pytest.approx(-Q / k_t, rel=1e-6)
    drop = rigid.q0[8] - fast.q0[8]          # the leading wheelset's centre, z
    assert drop == pytest.approx(Q / k_t, rel=2e-3)
    assert fast.q0[8] == pytest.approx(paper.q0[8], abs=2e-3 * Q / k_t)
    for s in (rigid, fast, paper):
        s.SC.Reset()


def test_lateral_element_relaxes_as_a_kelvin_element_in_series_with_linear_creep():
    """The track's lateral displacement y of a centred wheelset relaxes as
    dy/dt = -k_ty y / (c_ty + c_creep), c_creep = sum G a b C22 cos^2(gamma) / V over its
    wheels (Kalker's linear theory, small creepage)."""
    system = _system("flexible_massless")
    q, v = system.q0.copy(), system.v0.copy()
    base = system.track_base
    system.evaluate(0.0, q, v)
    rate0 = system.force[base]
    y0 = 1e-6
    v[base] += y0
    system.evaluate(0.0, q, v)
    rate = system.force[base] - rate0
    tr, veh = system.track, system.vehicle
    c_creep = 0.0
    for wheel in (0, 1):                          # the leading wheelset's wheels
        a, b = system.diag[wheel, wr.D_A], system.diag[wheel, wr.D_B]
        _, c22, _ = kalker_coefficients(a / b, veh.poisson_ratio)
        c_creep += veh.shear_modulus * a * b * c22 * math.cos(system.diag[wheel, wr.D_GAMMA]) ** 2
    expected = -tr.lateral_stiffness * y0 / (tr.lateral_damping + c_creep / SPEED)
    assert rate == pytest.approx(expected, rel=0.05)
    system.SC.Reset()


def test_spin_is_quasi_static_or_damped_by_creep_as_on_the_papers_track():
    """A spin offset d omega of the centred leading wheelset: on flexible_massless_spin (spin:
    dynamic) the creep torque about the axle changes as on the paper's track (the same creep
    forces on the same contact), within 15 % of Kalker's linear theory, -sum G a b C11 r^2
    d omega / V over its wheels (the hot path's coarse FASTSIM grid gives 12 % less at
    a/b = 0.49 and xi = 2e-6); on flexible_massless (quasi-static spin) no torque acts on the
    spin. The key belongs to the massless track only."""
    d_omega = 1e-4

    def torque_change(name):
        system = _system(name)
        q, v = system.q0.copy(), system.v0.copy()
        system.evaluate(0.0, q, v)
        torque0 = system.force[10]                 # about the leading wheelset's axle (local)
        v[10] += d_omega
        system.evaluate(0.0, q, v)
        system.SC.Reset()
        return system, torque0, system.force[10] - torque0

    paper = torque_change("flexible_discrete")[2]
    system, _, change = torque_change("flexible_massless_spin")
    assert system.track.spin == "dynamic"
    assert change == pytest.approx(paper, rel=1e-6)
    veh = system.vehicle
    kalker = 0.0
    for wheel in (0, 1):
        a, b = system.diag[wheel, wr.D_A], system.diag[wheel, wr.D_B]
        c11, _, _ = kalker_coefficients(a / b, veh.poisson_ratio)
        kalker -= (veh.shear_modulus * a * b * c11 * system.diag[wheel, wr.D_RADIUS] ** 2
                   * d_omega / SPEED)
    assert change == pytest.approx(kalker, rel=0.15)
    system, torque0, change = torque_change("flexible_massless")
    assert system.track.spin == "quasi_static" and torque0 == 0.0 and change == 0.0
    with pytest.raises(ConfigError, match="spin"):
        load_track({"name": "x", "type": "flexible", "spin": "dynamic",
                    "vertical": {"mass_kg": 200, "stiffness_kN_per_m": 7e4,
                                 "damping_kNs_per_m": 200},
                    "lateral": {"mass_kg": 500, "stiffness_kN_per_m": 2.5e4,
                                "damping_kNs_per_m": 500}})


def test_a_run_does_not_depend_on_the_runs_before_it_in_its_process():
    """A study's worker process runs one simulation after another with the same vehicle and
    track objects: curve A, then curve B at another speed, then A again gives A's run bit for
    bit (the balances' warm start, the contact tables and Exudyn's system start afresh)."""
    from tcsim.geometry import Route, standard_curve
    from tcsim.simulate import simulate
    vehicle = load_vehicle(builtin("vehicle", "freight_2axle"))
    track = load_track(builtin("track", "flexible_massless"))

    def run(l0, speed):
        route = Route(standard_curve(degree=5, R=600.0, H=0.1, l0=l0), straight_length=20.0,
                      arc_length=15.0, run_out=5.0)
        return simulate(route, vehicle, track, speed, settings={"max_step": 0.004})

    first, other, again = run(30.0, SPEED), run(20.0, 1.2 * SPEED), run(30.0, SPEED)
    assert [r.status for r in (first, other, again)] == ["ok"] * 3
    assert other.summary["QF1"] != first.summary["QF1"]
    assert again.summary["QF1"] == first.summary["QF1"]
    assert again.summary["steps"] == first.summary["steps"]
    for column in ("Q1L", "Y1R", "ws1_y", "ws1_spin", "rail_z_1L", "track_y_1"):
        assert np.array_equal(again.timeseries[column], first.timeseries[column]), column


def test_the_reduced_rail_damper_damps_the_wheelsets_bounce_as_the_papers_track_does():
    """The wheelsets' bounce on the pad springs in series with Hertz (27-64 Hz in the tangent
    on the straight): the paper's track damps it with its rail dampers (damping ratio 0.38),
    the massless rail without its damper hardly (0.07); with rail_damper: reduced (c_t at the
    quasi-static rail's rate) it is the paper's again, and no stiff mode holds the step."""
    from tcsim.stability import Linearization, dopri5_step_limit
    vehicle = load_vehicle(builtin("vehicle", "freight_2axle"))

    def bounce(track):
        lam = np.linalg.eigvals(Linearization(vehicle, load_track(builtin("track", track)),
                                              SPEED).matrix)
        zeta = min(-x.real / abs(x) for x in lam if 2 * math.pi * 27 < x.imag < 2 * math.pi * 64)
        return zeta, min(dopri5_step_limit([x]) for x in lam if x.real < 0)

    (paper, _), (undamped, _), (damped, limit) = (bounce(t) for t in (
        "flexible_discrete", "flexible_massless", "flexible_massless_damped"))
    assert undamped < 0.5 * paper
    assert damped == pytest.approx(paper, rel=0.15)
    assert limit > 4e-3


@pytest.mark.slow
def test_route_2_on_the_massless_track_gives_the_papers_design_criteria():
    """Route 2 (Bloss, 72.66 m, 130.21 km/h): the design criteria on the massless track
    (DOPRI5's step up to 4 ms) within the tolerances of docs/results.md against the paper's
    track (Route 1 misses P_CT by 1.4 %: docs/results.md)."""
    from tcsim.geometry import Route, standard_curve
    from tcsim.objectives import COMFORT_FILTERED, criterion_value
    from tcsim.simulate import simulate
    speed = 130.21 / 3.6
    route = Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=72.66), straight_length=50.0,
                  arc_length=100.0, run_out=15.0)
    vehicle = builtin("vehicle", "freight_2axle")
    runs = [simulate(route, vehicle, builtin("track", "flexible_discrete"), speed),
            simulate(route, vehicle, builtin("track", "flexible_massless"), speed,
                     settings={"max_step": 0.004})]
    assert [r.status for r in runs] == ["ok", "ok"]
    paper, fast = runs
    assert fast.summary["steps"] < paper.summary["steps"] / 4
    for criterion, tol, options in (("PCT_standing", 0.01, {}),
                                    ("QF1", 0.01, {"settings": COMFORT_FILTERED})):
        assert criterion_value(criterion, fast, route, **options) == pytest.approx(
            criterion_value(criterion, paper, route, **options), rel=tol)
    for key, tol in (("YQ_max", 0.03), ("sumY_max_kN", 0.03), ("QF1", 0.02)):
        assert fast.summary[key] == pytest.approx(paper.summary[key], rel=tol), key


def test_table_2_and_the_papers_studies_keep_the_papers_track():
    paper = builtin("track", "flexible_discrete")
    studies = sorted((ROOT / "studies").glob("route*.yaml")) + [ROOT / "studies" / "base.yaml"]
    assert len(studies) == 25
    for path in studies:
        assert Path(tcsim.load_study(str(path)).track_path).resolve() == paper.resolve(), path
    assert load_track(paper).massless is False
