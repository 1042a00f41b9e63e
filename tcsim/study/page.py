"""report.html: one self-contained page per study folder, for a browser (``tcsim report DIR
--html``; the runner rewrites it as the study runs).

The page holds the result (best.json's numbers with their units), each case's values, every
figure of figures/ embedded as PNG, the search history (the journal), the study as it resolved
(resolved.yaml) and the versions. While the study runs (no best.json yet) it shows the journal
so far with the criterion against evaluation, and reloads itself every RELOAD_S seconds. A
multi-route folder gets a page with the table of its routes, each linked to its own page.
Nothing outside the file is referenced: it can be mailed or archived as it is.
"""

from __future__ import annotations

import base64
import html
import io
import time
from pathlib import Path

from tcsim.atomic import write_atomic
from tcsim.objectives import CRITERION_UNITS as QF_UNITS
from tcsim.study.folder import PAGE, ResultFolder, best_units, read_json
from tcsim.study.journal import read_records

RELOAD_S = 30
_CSS = """body{font-family:sans-serif;margin:2em;max-width:1200px;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccc;padding:2px 8px;
font-size:90%;text-align:right}th{background:#f0f0f0}td.t,th.t{text-align:left}
figure{display:inline-block;margin:0.5em}figcaption{font-size:85%;text-align:center}
img{max-width:560px}pre{background:#f7f7f7;padding:1em;overflow:auto;font-size:85%}
.running{color:#a60}.done{color:#060}.failed{color:#a00}"""
# best.json's numbers shown in the result table: (key, label, unit; None: the criterion's)
_RESULT = (("QF", "optimum", None), ("QF_initial", "initial curve", None),
           ("QF_parabola", "3rd-degree parabola (own length)", None),
           ("ratio_initial", "optimum / initial", "-"), ("ratio_parabola", "optimum / parabola", "-"),
           ("R", "R", "m"), ("H", "H (cant)", "m"), ("l0", "l0", "m"),
           ("parabola_l0", "parabola's l0", "m"), ("speed_kmh", "speed", "km/h"),
           ("a_lim", "a_lim", "m/s^2"), ("degree", "degree", "-"), ("evaluations", "simulations", "-"),
           ("best_evaluation", "optimum at evaluation", "-"), ("stop_reason", "stopped", ""),
           ("wall_time", "wall time", "s"))
_HISTORY = ("i", "status", "QF", "phi", "penalty", "violation", "wall_time", "reason")


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    return html.escape(str(value))


def _table(heads, rows, text_columns=()) -> str:
    def cls(k):
        return ' class="t"' if k in text_columns else ""
    head = "".join(f"<th{cls(k)}>{html.escape(str(h))}</th>" for k, h in enumerate(heads))
    body = "".join("<tr>" + "".join(f"<td{cls(k)}>{_cell(v)}</td>" for k, v in enumerate(row))
                   + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _png(data: bytes, caption: str) -> str:
    src = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
    return (f'<figure><img src="{src}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def _live_figure(records, criterion) -> bytes | None:
    """The criterion against evaluation so far (a study still running has no figures yet)."""
    points = [(r["i"], r["QF"]) for r in records if r.get("QF") is not None]
    if not points:
        return None
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6, 3.2))
    ax = fig.subplots()
    ax.plot(*zip(*points), "o-", ms=3)
    ax.set_xlabel("evaluation")
    ax.set_ylabel(f"{criterion} [{QF_UNITS.get(criterion, '?')}]")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90)
    return buffer.getvalue()


def _page(title: str, body: list, running: bool) -> str:
    reload = f'<meta http-equiv="refresh" content="{RELOAD_S}">' if running else ""
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">" + reload
            + f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
            + "\n".join(body) + "</body></html>\n")


def study_page(folder) -> str:
    """The page of one study folder (best.json there, or a journal while it runs)."""
    result = ResultFolder(folder)
    folder = result.root
    best = _read_json(result.best)
    records = read_records(result.journal)
    name = best.get("name") if best else folder.name
    criterion = (best or {}).get("criterion") or _resolved_criterion(folder)
    case_unit = QF_UNITS.get(criterion, "?")  # a case's own value
    # the aggregate's (a relative objective's is a ratio: best.json's units)
    unit = best_units(best).get("QF", case_unit) if best else case_unit
    running = best is None
    body = [f"<h1>tcsim study {html.escape(str(name))}</h1>"]
    if running:
        body.append(f'<p class="running">running: {len(records)} evaluations in the journal '
                    f"(page written {time.strftime('%Y-%m-%d %H:%M:%S')}, reloads every "
                    f"{RELOAD_S} s)</p>")
    elif not best.get("admissible", True):
        body.append(f'<p class="failed">{html.escape(str(best.get("message", "")))}</p>')
    else:
        body.append(f'<p class="done">done: {criterion} {_cell(best.get("QF"))} {unit}, '
                    f"{_cell(best.get('stop_reason'))} after {_cell(best.get('evaluations'))} "
                    "simulations</p>")
    if best:
        rows = [(label, best.get(key), unit if u is None else u) for key, label, u in _RESULT
                if key in best]
        body += ["<h2>Result</h2>", _table(("", "value", "unit"), rows, (0, 2))]
        if best.get("formula"):
            body.append(f"<p>optimum: <code>{html.escape(best['formula'])}</code></p>")
        if best.get("cases"):
            body += ["<h2>Cases</h2>", _cases_table(best, case_unit)]
    figures = sorted(result.figures.glob("*.png")) if result.figures.is_dir() else []
    if figures and not running:
        body.append("<h2>Figures</h2>")
        body += [_png(p.read_bytes(), p.stem.replace("_", " ")) for p in figures]
    elif records:
        live = _live_figure(records, criterion)
        if live:
            body += ["<h2>Search so far</h2>", _png(live, f"{criterion} against evaluation")]
    if records:
        heads = [f"{criterion} [{unit}]" if k == "QF" else f"phi [{unit}]" if k == "phi" else
                 "wall time [s]" if k == "wall_time" else k for k in _HISTORY]
        body += [f"<h2>Search history ({len(records)} evaluations)</h2>",
                 _table(heads, [[r.get(k) for k in _HISTORY] for r in records], (1, 7))]
    resolved = result.resolved
    if resolved.exists():
        body += ["<h2>The study as resolved</h2>",
                 f"<pre>{html.escape(resolved.read_text(errors='replace'))}</pre>"]
    if best and best.get("versions"):
        body += ["<h2>Versions</h2>", _table(("package", "version"),
                                             sorted(best["versions"].items()), (0, 1))]
    return _page(f"tcsim {name}", body, running)


def _cases_table(best, unit) -> str:
    rows = []
    for case in best["cases"]:
        n = case["name"]
        rows.append((n, case.get("speed_kmh"), case.get("weight"),
                     best.get("QF_cases", {}).get(n), best.get("QF_cases_initial", {}).get(n),
                     best.get("QF_cases_parabola", {}).get(n)))
    return _table(("case", "speed [km/h]", "weight [-]", f"optimum [{unit}]",
                   f"initial [{unit}]", f"parabola [{unit}]"), rows, (0,))


def index_page(folder, bests: list) -> str:
    """The page of a multi-route folder: a row per route, linked to the route's page."""
    rows = []
    for b in bests:
        unit = best_units(b).get("QF", "?")
        link = f'<a href="{html.escape(b["name"])}/{PAGE}">{html.escape(b["name"])}</a>'
        rows.append("<tr>" + f'<td class="t">{link}</td>' + "".join(
            f"<td>{_cell(v)}</td>" for v in (
                b.get("criterion"), b.get("R"), b.get("H"), b.get("l0"), b.get("speed_kmh"),
                b.get("QF_initial"), b.get("QF"), b.get("QF_parabola"), b.get("ratio_initial")))
            + f"<td>{unit}</td></tr>")
    heads = ("route", "criterion", "R [m]", "H [m]", "l0 [m]", "v [km/h]", "QF initial",
             "QF optimum", "QF parabola", "optimum / initial", "QF unit")
    table = ("<table><tr>" + "".join(f"<th>{h}</th>" for h in heads) + "</tr>"
             + "".join(rows) + "</table>")
    return _page(f"tcsim {Path(folder).name}", [f"<h1>tcsim studies in {html.escape(Path(folder).name)}</h1>",
                                                 table], False)


def write_study_page(folder) -> Path:
    path = ResultFolder(folder).page
    write_atomic(path, study_page(folder))
    return path


def write_index_page(folder, bests: list) -> Path:
    path = ResultFolder(folder).page
    write_atomic(path, index_page(folder, bests))
    return path


def _read_json(path: Path):
    return read_json(path) if path.exists() else None


def _resolved_criterion(folder: Path) -> str:
    import yaml
    try:
        data = yaml.safe_load(ResultFolder(folder).resolved.read_text())
        return data["objective"]["criterion"]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return "QF"
