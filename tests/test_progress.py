"""Progress: plain lines with the count and the time left where the output is not a terminal, a
bar rewritten in place where it is, nothing with -q; the time left ignores what was read back."""

import io
import re

import pytest
from fakes import study_file

from tcsim.study import progress
from tcsim.study.cli import main
from tcsim.study.progress import CLEAR, Reporter, reporter


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


class FakeTerminal(io.StringIO):
    encoding = "ascii"

    def isatty(self):
        return True


@pytest.fixture
def clock(monkeypatch):
    c = Clock()
    monkeypatch.setattr(progress, "_clock", c)
    return c


def test_plain_lines_carry_the_count_and_a_time_left_from_new_steps_only(clock):
    lines = []
    with Reporter(lines.append).task("[s] optimization", 5, "simulations") as task:
        clock.now = 40.0                          # reading the journal back took 40 s
        task.step("eval 1", new=False)
        task.step("eval 2", new=False)
        clock.now = 70.0                          # one new simulation: 30 s
        task.step("eval 3")
        clock.now = 90.0                          # a rejected curve: no simulation
        task.step("eval 4", count=0)
        clock.now = 130.0
        task.step("eval 5")
    assert lines == [
        "eval 1  (1/5 simulations, reused)",
        "eval 2  (2/5 simulations, reused)",
        "eval 3  (3/5 simulations in 1 min 10 s, ~1 min 00 s left)",   # 2 left x 30 s
        "eval 4  (3/5 simulations in 1 min 30 s, ~1 min 40 s left)",   # 2 x (50 s / 1)
        "eval 5  (4/5 simulations in 2 min 10 s, ~45 s left)",         # 1 x (90 s / 2)
    ]


def test_a_bar_on_a_terminal_with_the_lines_above_it(clock, monkeypatch):
    monkeypatch.setenv("COLUMNS", "100")
    monkeypatch.delenv("TERM", raising=False)
    screen = FakeTerminal()
    r = Reporter(stream=screen)
    r("[s] initial curve: ok")                    # no task: a plain line
    with r.task("[s] optimization", 4, "simulations"):
        clock.now = 10.0
        r.step("[s] eval 1")
        with r.task("[s] inner", 2, "runs"):      # inside another: lines, not a second bar
            r.step("inner 1")
        clock.now = 20.0
        r.step("[s] eval 2")
    text = screen.getvalue()
    # what the terminal shows at each moment: the text between the clearings of the last line
    frames = text.split("\r\x1b[K")
    assert frames[0] == "[s] initial curve: ok\n"
    assert frames[1] == "[s] optimization |------------------------| 0/4 simulations in 0 s"
    assert frames[2].startswith("[s] eval 1\n[s] optimization |######------------------| "
                                "1/4 simulations in 10 s, ~30 s left")
    assert frames[3].startswith("inner 1  (1/2 runs in 0 s, ~0 s left)\n")
    assert frames[-2].startswith("[s] eval 2\n[s] optimization |############------------| "
                                 "2/4 simulations in 20 s, ~20 s left")
    assert frames[-1] == ""                       # the bar is gone when the task ends
    bars = [f.rsplit("\n", 1)[-1] for f in frames]
    assert all(len(b) < 100 for b in bars)


def test_a_narrow_terminal_drops_the_bar_not_the_figures(clock, monkeypatch):
    monkeypatch.setenv("COLUMNS", "50")
    screen = FakeTerminal()
    with Reporter(stream=screen).task("[route01] optimization", 100, "simulations"):
        pass
    shown = screen.getvalue().split("\r\x1b[K")[1]
    assert "|" not in shown and shown.startswith("[route01] optimization 0/100") and len(shown) < 50


def test_quiet_writes_nothing_even_on_a_terminal():
    screen = FakeTerminal()
    r = Reporter(stream=screen)
    r.quiet = True
    with r.task("x", 2, "runs"):
        r.step("one")
        r("a line")
    assert screen.getvalue() == ""


def test_the_api_progress_argument():
    lines = []
    assert reporter(lines.append) is not reporter(lines.append)
    r = reporter(lines.append)
    assert reporter(r) is r
    r("hello")
    assert lines == ["hello"]
    with pytest.raises(TypeError, match="progress: expected True, False, None or a function"):
        reporter("yes")


def test_the_command_line_draws_a_bar_on_a_terminal_and_nothing_with_q(tmp_path, fake,
                                                                        monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", "100")
    path = study_file(tmp_path, i_lim=4)
    screen = FakeTerminal()
    monkeypatch.setattr("sys.stdout", screen)
    assert main(["run", str(path)]) == 0
    frames = screen.getvalue().split("\r\x1b[K")
    bars = [f.rsplit("\n", 1)[-1] for f in frames if "optimization |" in f]
    assert bars and re.fullmatch(r"\[short\] optimization \|[#-]{24}\| \d/4 simulations in .*",
                                 bars[-1])
    assert frames[-1].splitlines()[-1].startswith("short: QF1 ")  # after the bar is gone
    screen = FakeTerminal()
    monkeypatch.setattr("sys.stdout", screen)
    assert main(["run", str(path), "-q"]) == 0
    assert screen.getvalue().count("\n") == 1 and screen.getvalue().startswith("short: QF1 ")
    assert "\r" not in screen.getvalue()


def test_a_stability_scan_counts_its_nonlinear_runs(monkeypatch, clock):
    from types import SimpleNamespace

    from tcsim import stability
    from tcsim.stability import table  # where the scan looks its steps up
    mode = SimpleNamespace(frequency=1.0, damping_ratio=0.1)
    monkeypatch.setattr(table, "linear_scan", lambda vehicle, track, speeds: [[mode]] * len(speeds))
    monkeypatch.setattr(table, "hunting", lambda modes: mode)
    runs = []

    def run(vehicle, track, speed, d, length, **where):
        clock.now += 20.0                         # each nonlinear run: 20 s
        runs.append((round(3.6 * speed), d, bool(where)))
        return stability.Motion(1e-4, 0.5, 1.0, 0.01, "none", "ok", (0.0, 0.0))
    monkeypatch.setattr(table, "disturbed_run", run)
    lines = []
    stability.stability_table(None, None, [60.0, 80.0], progress=lines.append)
    assert len(runs) == 4 and lines[0].startswith("stability: 60 km/h, ")
    assert lines[0].endswith("mm disturbance on the straight  (1/4 nonlinear runs in 20 s, "
                             "~1 min 00 s left)")
    assert lines[-1].endswith("(4/4 nonlinear runs in 1 min 20 s)")


def test_a_run_under_way_shows_on_the_bar_and_in_a_line_a_minute(clock, monkeypatch):
    from tcsim.simulate import WATCH
    monkeypatch.setenv("COLUMNS", "100")
    screen = FakeTerminal()
    with Reporter(stream=screen).task("[s] compare", 2, "simulations"):
        WATCH.get()(12.5, 40.2)                   # what a run in this thread calls
    assert screen.getvalue().split(CLEAR)[-2].endswith("0/2 simulations in 0 s, run 12.5/40.2 s")
    assert WATCH.get() is None                    # the task's end takes it away
    lines = []
    with Reporter(lines.append).task("[s] compare", 2, "simulations") as task:
        clock.now = 30.0
        WATCH.get()(10.0, 40.0)                   # half a minute: no line yet
        clock.now = 61.0
        WATCH.get()(20.0, 40.0)
        task.step("done 1")
        clock.now = 100.0
        WATCH.get()(5.0, 40.0)                    # 39 s after the last line
    assert lines == ["[s] compare: the run is at 20.0 of 40.0 s",
                     "done 1  (1/2 simulations in 1 min 01 s, ~1 min 01 s left)"]


@pytest.mark.slow
def test_a_simulation_tells_the_watch_its_simulated_time(monkeypatch):
    from tcsim import simulate as simulation
    from tcsim.geometry import Route, standard_curve
    from tcsim.model.parameters import builtin
    route = Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73), straight_length=10.0,
                  arc_length=40.0)
    monkeypatch.setattr(simulation, "WATCH_PERIOD", 0.0)  # at every step
    seen = []
    token = simulation.WATCH.set(lambda t, t_end: seen.append((t, t_end)))
    try:  # a run the lateral limit stops after a few steps
        r = simulation.simulate(route, builtin("vehicle", "freight_2axle"),
                                builtin("track", "flexible_discrete"), 20.0,
                                settings=dict(disturbance=0.004, lateral_limit=0.002))
    finally:
        simulation.WATCH.reset(token)
    assert r.status == "derailed" and len(seen) >= 2
    t, t_end = zip(*seen)
    assert list(t) == sorted(t) and t[-1] <= r.summary["simulated_time"] + 1e-12
    end = (r.summary["s_end"] - r.summary["s_start"]) / 20.0   # the whole run's end time
    assert all(e == pytest.approx(end) for e in t_end) and end > 10 * t[-1]


def test_the_time_left_counts_down_between_steps(clock, monkeypatch):
    monkeypatch.setenv("COLUMNS", "100")
    screen = FakeTerminal()
    with Reporter(stream=screen).task("[s] band", 3, "simulations") as task:
        clock.now = 30.0
        task.step()                               # 30 s each: 1 min left
        clock.now = 50.0
        task.simulated(1.0, 2.0)                  # a redraw 20 s later
    frames = screen.getvalue().split(CLEAR)
    assert frames[2].endswith("1/3 simulations in 30 s, ~1 min 00 s left")
    assert frames[3].endswith("1/3 simulations in 50 s, ~40 s left, run 1.0/2.0 s")
