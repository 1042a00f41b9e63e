"""Figures of a study's result, as in the paper's section 5: matplotlib Figures (no pyplot, so
no backend is chosen here and a notebook shows them inline), saved as PNG by :func:`save`.

Initial curve: broken line; optimum: solid; 3rd-degree parabola: broken (dash-dot). Each
figure's title names the route (study), criterion, R, H and v; figures along the route mark the
TC's start and end (dotted lines) and shade the QF stretch. Made from the reference runs, the
journal's records and best.json, so ``tcsim report DIR`` redraws them from a result folder.
"""

from __future__ import annotations

import io
import re
import threading
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from matplotlib.figure import Figure

from tcsim.atomic import ResultFileError, atomic_path
from tcsim.csvfile import read_csv
from tcsim.geometry import FAMILIES
from tcsim.objectives import CRITERION_UNITS as QF_UNITS
from tcsim.objectives import ObjectiveSettings, qf_along_route
from tcsim.study.folder import ResultFolder, best_units, curve_of, read_json
from tcsim.study.journal import EVALUATIONS, read_records
from tcsim.units import kmh

# matplotlib's text layout (its mathtext parser) is not thread-safe: the routes of a study on a
# Dask cluster, each in a thread, draw in turn
_DRAWING = threading.Lock()
STYLE = {"initial": dict(ls="--", color="C0", label="initial"),
         "best": dict(ls="-", color="C3", label="optimum"),
         "parabola": dict(ls="-.", color="C2", label="3rd-degree parabola"),
         # the families of practice (a study's band_curves): dotted, colours of their own
         **{name: dict(ls=":", color=f"C{4 + k}", label=name) for k, name in enumerate(FAMILIES)}}
CREEPAGES = {"xi": "longitudinal creepage [-]", "eta": "lateral creepage [-]",
             "spin": "spin creepage [1/m]"}
# (column, scale, y label, figure name)
SERIES = (
    ("body_y", 1e3, "car body lateral displacement y_b [mm]", "body_displacement"),
    ("ws1_ay", 1.0, "front wheelset lateral acceleration [m/s^2]", "wheelset_acceleration"),
)
# the car body's acceleration and jerk, each in the measures of tcsim.objectives (column
# suffix, y label): body_acceleration.png and body_jerk.png in the measure the study's criterion
# uses (felt by default), body_<...>_<measure>.png in the others
MEASURED = (("ay", "lateral acceleration [m/s^2]", "body_acceleration"),
            ("jy", "lateral jerk [m/s^3]", "body_jerk"))
MEASURES = {"felt": ("_felt", "felt", "felt: a body-fixed accelerometer's signal, gravity included"),
            "relative": ("", "relative", "relative: in the canted track frame, whose roll gives "
                         "the spikes at ramp kinks (not felt)"),
            "plan": ("_plan", "in-plan", "in plan: horizontal, in a frame that does not roll")}


def _style(label, info) -> dict:
    """The line style of a run, its label naming the family of a family's run."""
    family = info.get("family")
    style = STYLE[label]
    return dict(style, label=f"{style['label']} ({family})") if family and family != label else style


def _title(runs, best) -> str:
    """Route (study), criterion, R, H and v of a result."""
    info = best or next((info for info, _ in runs.values()), None)
    if info is None:
        return ""
    speed_kmh = info.get("speed_kmh", kmh(info.get("speed", float("nan"))))
    name = f"{info['name']}: " if "name" in info else ""
    return (f"{name}{info['criterion']}, R = {info['R']:g} m, H = {1000 * info['H']:g} mm, "
            f"v = {speed_kmh:.2f} km/h")


def _measure(runs, best) -> str:
    """The measure of the car body's motion the result's criterion uses (felt by default)."""
    info = best or next((info for info, _ in runs.values()), None) or {}
    return (info.get("objective") or {}).get("measure", "felt")


def _criterion(runs, best) -> str:
    info = best or next((info for info, _ in runs.values()), {})
    return info.get("criterion", "QF")


def _marks(ax, runs):
    """The TC's start and end (dotted) and the QF stretch (shaded) of the optimum's run (else
    the initial curve's)."""
    info = next((runs[label][0] for label in ("best", "initial") if label in runs), None)
    if info is None:
        return
    s_a, s_b = info["qf_stretch"]
    ax.axvspan(s_a, s_b, color="0.92", zorder=0, label="QF stretch")
    for s in info.get("tc", ()):
        ax.axvline(s, color="0.4", ls=":", lw=1.0)
    if "tc" in info:
        ax.text(info["tc"][0], 1.0, " TC", transform=ax.get_xaxis_transform(), va="top",
                fontsize=8, color="0.3")


def _figure(runs, best, size=(7, 4)):
    fig = Figure(figsize=size)
    ax = fig.subplots()
    ax.set_title(_title(runs, best), fontsize=9)
    ax.grid(alpha=0.3)
    return fig, ax


def _curve_figures(runs, best) -> dict:
    out = {}
    for name, quantity, ylabel in (("curvature", "curvature", "curvature k [1/m]"),
                                   ("ramp_slope", "ramp_slope", "ramp slope i [-]")):
        fig, ax = _figure(runs, best)
        for label, (info, _) in runs.items():
            curve = curve_of(info)
            l = np.linspace(0.0, curve.l0, 400)
            ax.plot(l, getattr(curve, quantity)(l), **_style(label, info))
        ax.set_xlabel("l [m] (along the TC)")
        ax.set_ylabel(ylabel)
        ax.legend()
        out[name] = fig
    return out


def _series_figure(runs, best, column, scale, ylabel, note=None):
    drawn = [(label, info, ts) for label, (info, ts) in runs.items()
             if ts is not None and column in ts]
    if not drawn:
        return None
    fig, ax = _figure(runs, best)
    _marks(ax, runs)
    for label, info, ts in drawn:
        ax.plot(ts["s"], scale * ts[column], lw=1.0, **_style(label, info))
    if note:
        ax.text(0.01, 0.02, note, transform=ax.transAxes, fontsize=7, color="0.3")
    ax.set_xlabel("s [m] (car body)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    return fig


def _creepage_figure(runs, best):
    """Creepages (rows: longitudinal xi, lateral eta, spin) of each wheel (columns)."""
    labels = [label for label in ("initial", "best") if label in runs and runs[label][1] is not None]
    if not labels:
        return None
    ts = runs[labels[-1]][1]
    wheels = sorted({c.split("_", 1)[1] for c in ts if c.startswith("xi_")})
    kinds = [k for k in CREEPAGES if any(f"{k}_{w}" in ts for w in wheels)]
    if not wheels or not kinds:
        return None
    fig = Figure(figsize=(3 * len(wheels), 2.2 * len(kinds) + 0.4))
    axes = fig.subplots(len(kinds), len(wheels), sharex=True, squeeze=False)
    fig.suptitle(_title(runs, best), fontsize=9)
    for row, kind in enumerate(kinds):
        for col, wheel in enumerate(wheels):
            ax = axes[row, col]
            _marks(ax, runs)
            for label in labels:
                column = f"{kind}_{wheel}"
                if column in runs[label][1]:
                    ax.plot(runs[label][1]["s"], runs[label][1][column], lw=0.8, **STYLE[label])
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(f"wheel {wheel}", fontsize=9)
            if col == 0:
                ax.set_ylabel(CREEPAGES[kind], fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("s [m]")
    axes[0, 0].legend(fontsize=7)
    return fig


def _wheelsets_figure(runs, best):
    """Lateral displacement of every wheelset and bogie frame (one panel each; initial and
    best curve)."""
    labels = [label for label in ("initial", "best") if label in runs and runs[label][1] is not None]
    if not labels:
        return None
    ts = runs[labels[-1]][1]
    columns = [c for c in ts if re.fullmatch(r"(ws|bogie)\d+_y", c)]
    if not columns:
        return None
    fig = Figure(figsize=(7, 1.5 * len(columns) + 0.6))
    axes = fig.subplots(len(columns), 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(_title(runs, best), fontsize=9)
    for ax, column in zip(axes, columns):
        _marks(ax, runs)
        for label in labels:
            if column in runs[label][1]:
                ax.plot(runs[label][1]["s"], 1e3 * runs[label][1][column], lw=0.8,
                        **STYLE[label])
        ax.set_ylabel(f"{column} [mm]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("s [m] (car body)")
    axes[0].legend(fontsize=7)
    return fig


def _qf_evaluations_figure(runs, records, best):
    """Fig. 4a: penalized QF of every evaluation against its number; peaks are penalties."""
    if not records:
        return None
    i = np.array([r["i"] for r in records])
    phi = np.array([r["phi"] for r in records], dtype=float)
    fig, ax = _figure(runs, best)
    ax.semilogy(i, phi, "-", color="0.5", lw=0.8)
    ax.semilogy(i, phi, ".", color="C0", ms=4)
    rejected = np.array([r["status"] != "ok" for r in records])
    if rejected.any():
        ax.semilogy(i[rejected], phi[rejected], "v", color="C3", ms=5, label="penalty")
    if best is not None:
        ax.semilogy([best["best_evaluation"]], [best["QF"]], "o", mfc="none", color="k", ms=9,
                    label=f"optimum {best['QF']:.5g} (evaluation {best['best_evaluation']})")
    criterion = _criterion(runs, best)
    # the evaluations' unit (a relative objective's: a ratio, best.json's units)
    unit = best_units(best)["QF"] if best is not None else QF_UNITS.get(criterion, "?")
    ax.set_xlabel("evaluation")
    ax.set_ylabel(f"{criterion} (penalized) [{unit}]")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    return fig


def _qf_distance_figure(runs, best):
    """Fig. 4b: QF against the distance travelled, for the optimum (and the initial curve)."""
    curves = []
    for label in ("best", "initial"):
        if label not in runs or runs[label][1] is None:
            continue
        info, ts = runs[label]
        route = SimpleNamespace(qf_stretch=tuple(info["qf_stretch"]))
        try:
            s, qf = qf_along_route(ts, route, info["criterion"], ObjectiveSettings(**info["objective"]))
        except (KeyError, ValueError):
            continue
        curves.append((label, s, qf, info["criterion"]))
    if not curves:
        return None
    fig, ax = _figure(runs, best)
    _marks(ax, runs)
    for label, s, qf, _ in curves:
        ax.plot(s, qf, **STYLE[label])
    criterion = curves[0][3]
    ax.set_xlabel("s [m] (car body)")
    ax.set_ylabel(f"{criterion} up to s [{QF_UNITS.get(criterion, '?')}]")
    ax.legend(fontsize=8)
    return fig


class FigureSet(dict):
    """{name: matplotlib Figure}; shown in a notebook as the figures themselves, each under its
    name (as PNG images, whatever the notebook's matplotlib backend)."""

    def __repr__(self):
        return f"FigureSet({', '.join(self)})"

    def _png(self, fig) -> bytes:
        buffer = io.BytesIO()
        with _DRAWING:
            fig.tight_layout()
            fig.savefig(buffer, dpi=90, format="png")
        return buffer.getvalue()

    def _ipython_display_(self):
        from IPython.display import Image, Markdown, display
        for name, fig in self.items():
            display(Markdown(f"**{name}**"))
            display(Image(data=self._png(fig), format="png"))


def figures(runs: dict, records: list, best: dict | None) -> FigureSet:
    """{name: Figure} of a result (a FigureSet): runs {label: (run.json content, time series
    or None)}, the journal's records and best.json's content (or None)."""
    out = _curve_figures(runs, best) if runs else {}
    for column, scale, ylabel, name in SERIES:
        out[name] = _series_figure(runs, best, column, scale, ylabel)
    measure = _measure(runs, best)
    for quantity, ylabel, name in MEASURED:
        for other in [measure] + [m for m in ("felt", "relative") if m != measure]:
            suffix, what, note = MEASURES[other]
            out[name if other == measure else f"{name}_{other}"] = _series_figure(
                runs, best, f"body_{quantity}{suffix}", 1.0, f"car body {what} {ylabel}", note)
    out["creepages"] = _creepage_figure(runs, best)
    out["wheelset_displacements"] = _wheelsets_figure(runs, best)
    out["qf_evaluations"] = _qf_evaluations_figure(runs, records, best)
    out["qf_distance"] = _qf_distance_figure(runs, best)
    return FigureSet((name, fig) for name, fig in out.items() if fig is not None)


def speed_figure(rows: list, criterion: str, case_speeds=()):
    """The criterion of each curve against speed (a multi-case study's band, band.csv's
    rows: curve, speed_kmh, criterion); the cases' speeds marked."""
    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    for label in STYLE:
        points = sorted((r["speed_kmh"], r["criterion"]) for r in rows
                        if r["curve"] == label and r.get("criterion") not in (None, ""))
        if points:
            v, q = zip(*points)
            ax.plot(v, q, marker="o", ms=3, **STYLE[label])
    for v in case_speeds:
        ax.axvline(v, color="0.6", ls=":", lw=1.0)
    ax.set_title(f"{criterion} across the speed band (dotted: the cases)", fontsize=9)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel(f"{criterion} [{QF_UNITS.get(criterion, '?')}]")
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


def save(figs: dict, folder) -> list:
    """Write each figure as folder/<name>.png; returns the files written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    with _DRAWING:
        for name, fig in figs.items():
            fig.tight_layout()
            with atomic_path(folder / f"{name}.png") as tmp:
                fig.savefig(tmp, dpi=120, format="png")
            paths.append(folder / f"{name}.png")
    return paths


def folder_figures(folder) -> dict:
    """Every figure of a result folder, drawn from its files (each checked: a damaged one
    raises ResultFileError or JournalError before anything is written)."""
    result = ResultFolder(folder)
    best_path = result.best
    best = read_json(best_path) if best_path.exists() else None
    runs = result.load_runs()
    try:
        figs = figures(runs, read_records(result.journal, EVALUATIONS), best)
    except KeyError as exc:  # a time series or record of another kind
        raise ResultFileError(f"{folder}: a run's timeseries.csv or the journal lacks {exc}; "
                              "delete the damaged file and run the study again") from None
    if best and best.get("cases") and result.band.exists():
        try:
            speeds = [float(c["speed_kmh"]) for c in best["cases"]]
        except (TypeError, KeyError, ValueError):
            raise ResultFileError(f"{best_path}: not a complete best.json (its cases lack "
                                  "speed_kmh); delete it and run again") from None
        figs["criterion_speed"] = speed_figure(
            read_csv(result.band, ("curve", "speed_kmh", "criterion")), best["criterion"],
            speeds)
    return figs


def study_figures(folder) -> list:
    """Draw every figure of a result folder into folder/figures/; returns the files written."""
    figures_folder = ResultFolder(folder).figures
    save(folder_figures(folder), figures_folder)
    return sorted(figures_folder.glob("*.png"))
