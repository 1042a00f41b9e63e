"""Linear stability on straight track.

References: Klingel's kinematic frequency f = V / (2 pi) sqrt(lambda / (r0 b0)) of a free
wheelset with the equivalent conicity lambda of the contact pair (WheelRailPair, at an amplitude
below the 1435 mm set-up's contact-point jump at 0.2 mm, where the centred tangent lives); the
car body's bounce on its four primary springs and dampers, a single-degree-of-freedom oscillator
f = sqrt(4 k_z / m_b) / (2 pi) sqrt(1 - zeta^2), zeta = 4 c_z / (2 sqrt(4 k_z m_b)); a sine's
half peak-to-peak is its amplitude and its up-crossings come at V / wavelength; in steady
curving the track shift forces of a car of mass M balance its uncompensated lateral force,
sum Y = M (g sin phi - V^2 / R cos phi) along the canted track plane (phi = asin(h / s0)).
"""

import json
import math

import numpy as np
import pytest

from tcsim.contact.pair import WheelRailPair
from tcsim.csvfile import read_units
from tcsim.geometry import standard_curve
from tcsim.model.parameters import GRAVITY, builtin, load_track, load_vehicle
from tcsim.stability import (
    SMALL_DISTURBANCE,
    WINDOW,
    Arc,
    Linearization,
    Motion,
    arc_series,
    disturbed_run,
    free_wheelsets,
    klingel_frequency,
    linear_critical_speed,
    nonlinear_critical_speed,
    sustained_motion,
)
from tcsim.stability.__main__ import main

VEHICLE = load_vehicle(builtin("vehicle", "freight_2axle"))
TRACK = load_track(builtin("track", "flexible_discrete"))


@pytest.mark.parametrize("kmh", [10.0, 20.0])
@pytest.mark.parametrize("name", ["freight_2axle", "passenger_coach"])
def test_free_wheelset_hunts_at_klingels_frequency(kmh, name):
    vehicle = load_vehicle(builtin("vehicle", name))  # the coach's wheelsets under its frames
    mode = Linearization(free_wheelsets(vehicle), TRACK, kmh / 3.6).hunting()
    conicity = WheelRailPair().equivalent_conicity(0.1e-3)        # 0.11
    klingel = klingel_frequency(kmh / 3.6, conicity, vehicle.rolling_radius,
                                0.5 * vehicle.contact_distance)
    assert mode.wheelset_share > 0.9
    assert mode.frequency == pytest.approx(klingel, rel=0.05)


def test_car_body_bounce_is_the_single_degree_of_freedom_oscillator():
    modes = Linearization(VEHICLE, TRACK, 60 / 3.6).modes()
    k, c, m = 4 * VEHICLE.suspension_stiffness[2], 4 * VEHICLE.suspension_damping[2], \
        VEHICLE.body_mass
    zeta = c / (2 * math.sqrt(k * m))
    f = math.sqrt(k / m) / (2 * math.pi) * math.sqrt(1 - zeta**2)
    bounce = min(modes, key=lambda mode: abs(mode.frequency - f))
    assert bounce.wheelset_share < 0.01
    # the wheelsets on their Hertzian contacts and rail pads are in series with the springs
    assert bounce.frequency == pytest.approx(f, rel=0.02)
    assert bounce.damping_ratio == pytest.approx(zeta, rel=0.03)


def test_linear_critical_speed_interpolates_the_zero_crossing():
    assert linear_critical_speed([60, 40, 80], [-0.01, 0.03, -0.02]) == pytest.approx(55.0)
    assert linear_critical_speed([40, 60], [0.01, 0.02]) is None
    assert linear_critical_speed([40, 60], [-0.01, 0.02]) == 40.0


def _cycle_series(amplitude, wavelength=10.0, decay=0.0, angle_deg=3.0, speed=20.0):
    """Time series of both wheelsets swaying as amplitude exp(-decay s) sin(2 pi s / L)."""
    s = np.linspace(0.0, 100.0, 20001)
    y = amplitude * np.exp(-decay * s) * np.sin(2 * math.pi * s / wavelength)
    ts = {"s": s, "t": s / speed, "ws1_y": y, "ws2_y": 0.5 * y}
    for w in ("1L", "1R", "2L", "2R"):
        ts[f"gamma_max_{w}"] = np.full_like(s, math.radians(angle_deg))
    return ts


def test_sustained_small_cycle():
    m = sustained_motion(_cycle_series(2e-3))
    assert m.amplitude == pytest.approx(2e-3, rel=1e-4)
    assert m.frequency == pytest.approx(20.0 / 10.0, rel=1e-3)   # V / wavelength
    assert m.growth == pytest.approx(1.0, rel=1e-3) and m.cycle == "small"


def test_decaying_motion_and_flange_cycle():
    # amplitude ratio between the last two 20 m windows: exp(-20 decay)
    m = sustained_motion(_cycle_series(2e-3, decay=0.01))
    assert m.growth == pytest.approx(math.exp(-0.2), rel=1e-2) and m.cycle == "none"
    assert sustained_motion(_cycle_series(5.5e-3, angle_deg=19.0)).cycle == "flange"
    assert sustained_motion(_cycle_series(0.05e-3)).cycle == "none"


def test_a_run_that_derailed_at_once_is_a_flange_cycle_and_a_short_ok_run_an_error():
    ts = {k: v[:40] for k, v in _cycle_series(4e-3).items()}       # 0.2 m
    m = sustained_motion(ts, status="derailed")
    assert m.cycle == "flange" and m.amplitude > 0 and m.growth == math.inf
    with pytest.raises(ValueError, match="shorter than two windows"):
        sustained_motion(ts)


def test_nonlinear_critical_speed_is_the_lowest_speed_with_a_cycle():
    def motion(cycle):
        return Motion(1e-3, 1.0, 1.0, 0.05, cycle)
    motions = [[motion("none"), motion("none")], [motion("none"), motion("flange")],
               [motion("small"), motion("flange")]]
    assert nonlinear_critical_speed([40, 60, 80], motions) == 60
    assert nonlinear_critical_speed([40], [[motion("none")] * 2]) is None


@pytest.mark.slow
def test_flange_cycle_above_and_decay_below_the_critical_speed():
    """Default set-up at 140 km/h (linear hunting damping -0.026): the large disturbance ends in
    the flange-root cycle; rails inclined 1:20 at 100 km/h (damping +0.15): it decays."""
    fast = disturbed_run(VEHICLE, TRACK, 140 / 3.6, 5e-3, length=100.0)
    assert fast.cycle == "flange" and fast.amplitude > 4e-3 and fast.growth > 1.0
    assert fast.frequency == pytest.approx(3.14, rel=0.2)     # the linear hunting frequency
    steep = load_vehicle(builtin("vehicle", "variants/rail_1in20"))
    calm = disturbed_run(steep, TRACK, 100 / 3.6, 5e-3, length=100.0)
    assert calm.cycle == "none" and calm.growth < 0.8 and calm.amplitude < 2e-3


def test_arc_run_balances_the_uncompensated_lateral_force():
    """Through Route 1's Bloss curve into its arc (R 1200 m, cant 75 mm) at 60 km/h, below the
    balancing speed: over the last window the wheelsets' track shift forces are the car's
    uncompensated lateral force (a cycle's inertia forces average out), and the wheelsets run
    towards the outer (right) rail, the leading one beyond the contact-point jump."""
    speed, R, cant = 60 / 3.6, 1200.0, 0.075
    series, status = arc_series(VEHICLE, TRACK, speed, SMALL_DISTURBANCE,
                                Arc(standard_curve(degree=5, R=R, H=cant, l0=48.73)), 50.0)
    assert status == "ok"
    assert series["s"][-1] - series["s"][0] == pytest.approx(50.0, abs=0.1)
    last = series["s"] > series["s"][-1] - WINDOW
    sum_y = np.mean((series["Y1L"] - series["Y1R"] + series["Y2L"] - series["Y2R"])[last])
    phi = math.asin(cant / VEHICLE.contact_distance)
    mass = VEHICLE.body_mass + 2 * VEHICLE.wheelset_mass
    expected = mass * (GRAVITY * math.sin(phi) - speed**2 / R * math.cos(phi))    # 9.0 kN
    assert sum_y == pytest.approx(expected, rel=0.03)
    offsets = sustained_motion(series).offsets
    assert offsets[0] < -0.5e-3 and offsets[1] < 0.0


def test_entry_point_checks_before_writing(tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as info:  # argparse: the speed's range
        main(["--speed", "-5", "--out", str(out)])
    assert info.value.code == 2 and "--speed" in capsys.readouterr().err
    assert main(["--speed", "60", "--out", str(out), "--vehicle", str(tmp_path / "no.yaml")]) \
        == 2
    assert "no such vehicle file" in capsys.readouterr().err
    assert main(["--speed", "60", "--out", str(out), "--arc", "1200", "800", "50"]) == 2
    assert "--arc" in capsys.readouterr().err
    assert not out.exists()


def test_entry_point_linear_scan(tmp_path):
    out = tmp_path / "out"
    assert main(["--speed", "100", "--speed", "20", "--out", str(out), "--linear-only",
                 "--linear-step", "10"]) == 0
    lines = (out / "stability.csv").read_text().splitlines()
    assert lines[0].startswith("speed_kmh,amplitude_mm,frequency_hz,damping_ratio,cycle")
    assert [float(line.split(",")[0]) for line in lines[1:]] == [20.0, 100.0]
    units = read_units(out / "stability.csv")            # stability_units.csv beside it
    assert list(units) == lines[0].split(",")
    assert units["speed_kmh"] == "km/h" and units["frequency_hz"] == "Hz"
    assert units["amplitude_mm"] == "mm" and units["damping_ratio"] == "-"
    assert (out / "bifurcation.png").stat().st_size > 0
    assert (out / "root_locus.png").stat().st_size > 0
    summary = json.loads((out / "stability.json").read_text())
    assert summary["linear_speeds_kmh"] == [10.0 * k for k in range(1, 11)]
    assert 20.0 < summary["linear_kmh"] < 40.0        # the default set-up's first crossing


@pytest.mark.slow
def test_study_command_uses_the_study_vehicle_and_track(tmp_path):
    """tcsim stability STUDY: the study's vehicle and track, linear analysis at its speed."""
    from tcsim.study.cli import main as cli
    out = tmp_path / "stab"
    assert cli(["stability", "table2", "--out", str(out)]) == 2      # a multi-route study
    assert not out.exists()
    assert cli(["stability", "route01", "--speed", "60", "--linear-only", "--out", str(out)]) == 0
    rows = (out / "stability.csv").read_text().splitlines()
    assert rows[0].startswith("speed_kmh,amplitude_mm,frequency_hz,damping_ratio,cycle")
    speed, _, frequency, damping = rows[1].split(",")[:4]
    assert float(speed) == 60.0
    assert 0.5 < float(frequency) < 3.0 and float(damping) < 0.0   # hunting above 29 km/h
