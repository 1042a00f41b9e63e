"""Progress of a study: lines, and counted tasks shown as a bar on a terminal; how the
lines' numbers read (:func:`fmt`, :func:`duration`).

A :class:`Reporter` takes progress lines (call it with one) and counted tasks: an optimization
(its simulations up to i_lim), a band check or ``compare --speed`` (curves x speeds), ``compare``
(studies x curves), a noise scan (its points), a stability scan (its nonlinear runs)::

    with reporter.task("[route01] optimization", 100, "simulations"):
        ...
        reporter.step("[route01] eval 12 ...", new=True)   # one simulation done

On a terminal (the reporter writes to standard output and it is a tty) the open task is a bar
on the last line, ``label |#####-----| 12/100 simulations in 1 min 10 s, ~8 min left``, rewritten
in place, with every line printed above it. Elsewhere (a file, a pipe, a notebook, a logger,
the function of the API's ``progress=``) each step's line ends with the same figures,
``(12/100 simulations in 1 min 10 s, ~8 min left)``. The time left is judged from this run's
own steps only: a step read from a journal or reused from a run folder (``new=False``) counts
towards the total but not towards the rate. A task opened inside another one (or in another
thread while one is shown) gives lines, not a second bar.

Inside a run (a simulation in the task's thread; tcsim.simulate.WATCH) the bar ends with the
run's simulated time, ``run 12.5/40.2 s``, updated twice a second; in plain lines a run says
how far it got once a minute (``[route01] optimization: the run is at 12.5 of 40.2 s``), so a
short run adds no line.

The Python API's ``progress``: True prints (a bar on a terminal), False keeps quiet (the
logger ``tcsim.study`` at DEBUG), None sends the lines to that logger at INFO, a function is
given each line (:func:`reporter`). The command line's ``-q`` sets :attr:`Reporter.quiet`.
"""

from __future__ import annotations

import logging
import math
import os
import shutil
import sys
import threading
import time

log = logging.getLogger("tcsim.study")
BAR_WIDTH = 24  # characters of the bar itself, at most
FIGURES_WIDTH = 45  # room for '100/100 simulations in 1 h 10 min, ~2 h 30 min left'
CLEAR = "\r\x1b[K"  # to the start of the line, erased (the bar's line)
LINE_PERIOD = 60.0  # [s] of wall time between the plain lines of a run under way
_clock = time.perf_counter


def fmt(value) -> str:
    """A criterion's value in a progress line (``-`` for none)."""
    return "   -      " if value is None else f"{value:.5g}"


def short(value) -> str:
    """A criterion's value in a repr (``None`` for none)."""
    return "None" if value is None else f"{value:.5g}"


def of_case(case) -> str:
    """`` (case, speed)`` of a named case; nothing for a study's own running condition."""
    return f" ({case.name}, {case.speed_kmh:.2f} km/h)" if case.name else ""


def duration(seconds) -> str:
    """A duration to the precision a person reads it at: 42 s, 3 min 05 s, 2 h 07 min."""
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


class Task:
    """A counted piece of work of a :class:`Reporter` (see the module); closes itself when
    its count reaches the total."""

    def __init__(self, reporter: Reporter, label: str, total: int, unit: str, bar: bool):
        self.reporter, self.label, self.total, self.unit = reporter, label, int(total), unit
        self.bar = bar
        self.done = self.new = 0
        self.finish = math.nan  # the expected end (on the clock of _clock)
        # since: the first of the new steps; since_line: the last line
        self.started = self.since = self.since_line = _clock()
        self.closed = False
        self.within, self.watch = "", None  # the run under way; the WATCH it set (a token)
        if self.total <= 0:
            self.close()

    def step(self, line: str | None = None, new: bool = True, count: int = 1):
        """``count`` units done (0: a line of the task that finishes none), with their line;
        ``new``: done by this run (not read from a journal or a run folder)."""
        self.done += count
        self.within, self.since_line = "", _clock()
        now = _clock()
        if new:
            self.new += count
        elif self.new == 0:  # the journal's steps take no time: the rate starts after them
            self.since = now
        if new and self.new:  # when the rest will be done at this run's rate so far
            self.finish = now + (now - self.since) / self.new * (self.total - self.done)
        if self.bar:
            self.reporter.write(line)
        elif line is not None:
            self.reporter.write(f"{line}  ({self.figures(new)})")
        if self.done >= self.total:
            self.close()

    def figures(self, new: bool = True) -> str:
        """``12/100 simulations in 1 min 10 s, ~8 min left`` (``reused`` for a step that
        is not new: read from a journal or a run folder)."""
        if not new:
            return f"{self.done}/{self.total} {self.unit}, reused"
        now = _clock()
        text = f"{self.done}/{self.total} {self.unit} in {duration(now - self.started)}"
        if self.new and self.done < self.total:  # counting down between the steps
            text += f", ~{duration(max(self.finish - now, 0.0))} left"
        return text

    def render(self, columns: int, fill="#", empty="-") -> str:
        """The bar's line, at most ``columns - 1`` characters."""
        # the bar's width is the same at every step: room is kept for the longest figures
        width = min(BAR_WIDTH, columns - len(self.label) - FIGURES_WIDTH - 5)
        head = self.label
        if width >= 8:  # else too narrow: the figures alone
            full = round(width * min(self.done / self.total, 1.0))
            head += f" |{fill * full}{empty * (width - full)}|"
        line = f"{head} {self.figures()}"
        if self.within and len(line) + len(self.within) + 2 < columns:
            line += f", {self.within}"
        return line[:columns - 1]

    def simulated(self, t: float, t_end: float):
        """A run of the task is at simulated time t of t_end [s] (tcsim.simulate.WATCH)."""
        self.within = f"run {t:.1f}/{t_end:.1f} s"
        if self.bar:
            self.reporter.write(None)
        elif _clock() - self.since_line >= LINE_PERIOD:
            self.since_line = _clock()
            self.reporter.write(f"{self.label}: the run is at {t:.1f} of {t_end:.1f} s")

    def close(self):
        if not self.closed:
            self.closed = True
            if self.watch is not None:
                from tcsim.simulate import WATCH
                WATCH.reset(self.watch)
            self.reporter.closed(self)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Reporter:
    """Progress lines and tasks (see the module): to ``sink`` (a function of one line), or
    printed to ``stream`` (default: the standard output of the moment) with a bar when it is
    a terminal; nothing at all when :attr:`quiet`."""

    def __init__(self, sink=None, stream=None):
        self.sink, self.stream, self.quiet = sink, stream, False
        self.lock = threading.RLock()
        self.local = threading.local()  # .tasks: the tasks open in a thread, innermost last
        self.shown = None               # the task whose bar is drawn

    def __call__(self, line: str):
        """A progress line."""
        self.write(line)

    def task(self, label: str, total: int, unit: str) -> Task:
        """A task of ``total`` units, shown until closed (use it as a context manager)."""
        with self.lock:
            tasks = self._tasks()
            bar = not tasks and self.shown is None and self._terminal()
            task = Task(self, label, total, unit, bar)
            if not task.closed:
                if not tasks and not self.quiet:  # its runs say how far they got
                    from tcsim.simulate import WATCH
                    task.watch = WATCH.set(task.simulated)
                tasks.append(task)
                if bar:
                    self.shown = task
                    self._stream().write(CLEAR)
                    self._draw()
            return task

    def step(self, line: str | None = None, new: bool = True, count: int = 1):
        """A step of this thread's innermost open task (:meth:`Task.step`); without one, the
        line alone."""
        tasks = self._tasks()
        if tasks:
            tasks[-1].step(line, new, count)
        elif line is not None:
            self.write(line)

    # -- output ---------------------------------------------------------------------------
    def write(self, line: str | None):
        """A line (None: none), above the bar if one is shown, which is redrawn."""
        if self.quiet:
            return
        if self.sink is not None:
            if line is not None:
                self.sink(line)
            return
        with self.lock:
            stream = self._stream()
            if self.shown is not None:
                stream.write(CLEAR)
            if line is not None:
                stream.write(line + "\n")
            self._draw()

    def closed(self, task: Task):
        with self.lock:
            tasks = self._tasks()
            if task in tasks:
                tasks.remove(task)
            if self.shown is task:
                self.shown = None
                if not self.quiet:
                    self._stream().write(CLEAR)
                    self._stream().flush()

    def _draw(self):
        stream = self._stream()
        if self.shown is not None:
            utf = "utf" in (getattr(stream, "encoding", None) or "").lower()
            columns = shutil.get_terminal_size((80, 24)).columns
            stream.write(self.shown.render(columns, *(("\u2588", "\u2591") if utf else ())))
        stream.flush()

    def _tasks(self) -> list:
        if not hasattr(self.local, "tasks"):
            self.local.tasks = []
        return self.local.tasks

    def _stream(self):
        return self.stream if self.stream is not None else sys.stdout

    def _terminal(self) -> bool:
        if self.sink is not None or self.quiet or os.environ.get("TERM") == "dumb":
            return False
        try:
            return self._stream().isatty()
        except (AttributeError, ValueError):  # no isatty, or a closed stream
            return False


def reporter(progress) -> Reporter:
    """The Reporter of the API's ``progress`` argument: True prints the lines (with a bar on
    a terminal), False sends them to the logger ``tcsim.study`` at DEBUG, None at INFO, a
    function is given each line, a Reporter is itself; raises TypeError for anything else."""
    if isinstance(progress, Reporter):
        return progress
    if progress is True:
        return Reporter()
    if progress is False:
        return Reporter(log.debug)
    if progress is None:
        return Reporter(log.info)
    if not callable(progress):
        raise TypeError(f"progress: expected True, False, None or a function of one line, got "
                        f"{type(progress).__name__}")
    return Reporter(progress)
