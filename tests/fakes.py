"""Stand-ins for the simulation, shared by the tests (and by the scripts some tests run in
other processes: ``sys.path.insert(0, TESTS); from fakes import FakeSimulation``).

FakeSimulation and StepJerk take the arguments of tcsim.simulate.simulate and return a
result with its time series, its status and ``save``; use_simulator puts one in place of the
evaluator's simulation; study_file writes a short study of Route 1's curve."""

import json
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from scipy import signal

from tcsim.study import evaluator

REPO = Path(__file__).resolve().parents[1]
BASE = REPO / "studies" / "base.yaml"


class FakeResult:
    def __init__(self, timeseries, status="ok", reason=""):
        self.timeseries, self.status, self.reason = timeseries, status, reason
        self.summary = {"status": status, "reason": reason}

    def save(self, folder):
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        names = list(self.timeseries)
        rows = np.column_stack([self.timeseries[n] for n in names])
        np.savetxt(folder / "timeseries.csv", rows, delimiter=",", header=",".join(names),
                   comments="")
        (folder / "summary.json").write_text(json.dumps(self.summary))


class FakeSimulation:
    """Body lateral acceleration = the track's v^2 k through a 1 Hz second-order low-pass
    (a deterministic stand-in: smoother curvature, smaller jerk)."""

    def __init__(self):
        self.calls = 0

    def __call__(self, route, vehicle, track, speed, settings=None, out_dir=None):
        self.calls += 1
        dt = 0.01
        t = np.arange(0.0, (route.length - 1e-6) / speed, dt)
        s = speed * t
        sos = signal.butter(2, 1.0, fs=1 / dt, output="sos")
        acc = signal.sosfilt(sos, speed**2 * route.curvature(s))
        ts = {"t": t, "s": s, "v": np.full_like(t, speed), "body_y": acc / 40.0, "body_ay": acc,
              "body_jy": np.gradient(acc, t), "body_ay_felt": acc, "body_jy_felt": np.gradient(acc, t),
              "ws1_ay": 2 * acc, "xi_1L": acc / 1e3, "body_roll": route.cant(s)}
        result = FakeResult(ts)
        if out_dir is not None:
            result.save(out_dir)
            if settings and settings.get(evaluator.SOLUTION_SETTING):
                (Path(out_dir) / "solution.txt").write_text("fake")
        return result


def use_simulator(monkeypatch, sim):
    """The evaluator simulates with ``sim`` and needs no vehicle or track models."""
    monkeypatch.setattr(evaluator, "simulate", sim)
    monkeypatch.setattr(evaluator, "load_models",
                        lambda study: (SimpleNamespace(contact_distance=1.5, semi_wheelbase=3.16),
                                                  None))
    return sim


def study_file(folder: Path, name="short.yaml", i_lim=12, extra=""):
    path = folder / name
    path.write_text(textwrap.dedent(f"""
        extends: {BASE}
        route: {{speed_kmh: 87.33, straight_length: 15.0, l0: 30.0, arc_length: 20.0, run_out: 5.0}}
        optimizer: {{i_lim: {i_lim}}}
        output: {folder / 'out'}
        """) + extra)
    return path


class StepJerk:
    """Felt jerk 1.5 m/s^3 on the TC and 0.5 on the arc, plus a 60 Hz ripple of 2 m/s^3 (which a
    10 Hz low-pass removes); relative jerk 2.0, plan 3.0 everywhere; the trailing wheelset
    oscillates by 2 mm with a 10 m wavelength: closed-form values to check against."""

    def __init__(self):
        self.calls = 0

    def __call__(self, route, vehicle, track, speed, settings=None, out_dir=None):
        self.calls += 1
        t = np.arange(0.0, (route.length - 1e-6) / speed, 0.0025)
        s = speed * t
        one = np.ones_like(t)
        felt = np.where(s < route.tc_end, 1.5, 0.5) + 2.0 * np.sin(2 * np.pi * 60.0 * t)
        ts = {"t": t, "s": s, "body_ay": 0 * t, "body_jy": 2.0 * one, "body_ay_plan": 0 * t,
              "body_jy_plan": 3.0 * one, "body_ay_felt": 0 * t, "body_jy_felt": felt,
              "ws2_y": 0.002 * np.sin(2 * np.pi * s / 10.0)}
        result = FakeResult(ts)
        if out_dir is not None:
            result.save(out_dir)
        return result


def run_study(study, **options):
    """tcsim.run of a single-route study into its own output folder; best.json's content."""
    from tcsim.study import runner
    return runner.run(study, study.output, **options).best
