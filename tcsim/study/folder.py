"""A study's result folder: every name in it, the one builder of run.json and best.json, its
models/, the checks before anything is written, and the readers of its files.

A result folder is self-contained (its run.json files name the vehicle and track files copied
into it, by relative paths), so it can be moved. It holds::

    resolved.yaml        the study with every default filled (vehicle and track, the cases'
                         too: models/)
    models/              the vehicle and track files the study and its cases resolved to
                         (their chains of ``extends`` merged, their profiles beside them)
    evaluations.jsonl    the journal (one line per evaluation; tcsim.study.journal)
    cases.jsonl          with cases: the journal of the cases' simulations (one line per
                         case of an evaluation), so that an interrupted evaluation resumes
                         case by case
    best.json            optimum, QF of the initial curve and of the parabola, versions
    runs/initial/, runs/parabola/, runs/best/
                         timeseries.csv, summary.json, run.json (curve, QF stretch, the
                         model files relative to the run's folder) and the Exudyn solution file;
                         with cases, one such folder per case (runs/<label>/<case>/) and a
                         run.json of the aggregate
    runs/band/, band.csv with cases: the curves across the speed band (tcsim.study.band)
    runs/same_length/, same_length.csv
                         a fleet study's families at the optimum's length
                         (tcsim.study.fleet.same_length, docs/make_fleet.py --same-length)
    figures/*.png        see tcsim.study.plots
    report.html          the study's page (tcsim.study.page)
    noise/               tcsim noise: noise.json, noise.csv
    .lock                the folder's lock: one study at a time (tcsim.study.lock)

A multi-route study's folder holds one such folder per route and report.md, report.csv (and
design.md, design.csv of a design study) beside them. Every CSV table has its units beside
it, <name>_units.csv (tcsim.csvfile). Every file but the journals is written atomically
(tcsim.atomic). Nothing else in tcsim spells these names (a test checks it).
"""

from __future__ import annotations

import filecmp
import json
import math
import os
import platform
import shutil
from pathlib import Path

import yaml

from tcsim import geometry, timeseries
from tcsim.atomic import ResultFileError, atomic_path, write_atomic
from tcsim.objectives import CRITERION_UNITS
from tcsim.study.errors import StudyError
from tcsim.study.journal import CASES, EVALUATIONS, check_journal, dumps
from tcsim.units import kmh

# -- the names ---------------------------------------------------------------------------------
BEST = "best.json"
RUN = "run.json"
JOURNAL = "evaluations.jsonl"
CASES_JOURNAL = "cases.jsonl"            # a multi-case study's journal of single cases
RESOLVED = "resolved.yaml"
RUNS_FOLDER = "runs"
MODELS = "models"                        # folder of the resolved vehicle and track files
FIGURES = "figures"
BAND = "band.csv"                        # a multi-case study's curves across its speed band
BAND_RUNS = "band"                       # runs/band/: their runs
SAME_LENGTH = "same_length.csv"          # a fleet's families at the optimum's length
SAME_LENGTH_RUNS = "same_length"         # runs/same_length/: their runs
PAGE = "report.html"
NOISE = "noise"                          # tcsim noise's folder
SIMULATION = "simulate_"                 # <output>/simulate_<curve>/: tcsim simulate's
NOISE_JSON, NOISE_CSV = "noise.json", "noise.csv"
REPORT_MD, REPORT_CSV = "report.md", "report.csv"   # beside a multi-route study's routes
DESIGN_MD, DESIGN_CSV = "design.md", "design.csv"   # beside a design study's routes
MULTI_FILES = (REPORT_MD, REPORT_CSV, DESIGN_MD, DESIGN_CSV)
STUDY_FILES = (BEST, JOURNAL, CASES_JOURNAL, RESOLVED)  # what makes a folder a study's

RUNS = ("initial", "parabola", "best")   # the reference runs, runs/<label>/
# the curves a study names: its own and the families of practice, each at its own length
NAMED_CURVES = ("initial", "best", "parabola", *geometry.FAMILIES)


class ResultFolder:
    """The result folder at ``root``: its paths, checks and writers."""

    def __init__(self, root):
        self.root = Path(root)

    def __repr__(self):
        return f"ResultFolder({str(self.root)!r})"

    # paths
    best = property(lambda self: self.root / BEST)
    journal = property(lambda self: self.root / JOURNAL)
    cases_journal = property(lambda self: self.root / CASES_JOURNAL)
    resolved = property(lambda self: self.root / RESOLVED)
    models = property(lambda self: self.root / MODELS)
    figures = property(lambda self: self.root / FIGURES)
    band = property(lambda self: self.root / BAND)
    band_runs = property(lambda self: self.root / RUNS_FOLDER / BAND_RUNS)
    same_length = property(lambda self: self.root / SAME_LENGTH)
    same_length_runs = property(lambda self: self.root / RUNS_FOLDER / SAME_LENGTH_RUNS)
    page = property(lambda self: self.root / PAGE)
    noise = property(lambda self: self.root / NOISE)
    noise_json = property(lambda self: self.root / NOISE / NOISE_JSON)
    noise_csv = property(lambda self: self.root / NOISE / NOISE_CSV)
    report_md = property(lambda self: self.root / REPORT_MD)
    report_csv = property(lambda self: self.root / REPORT_CSV)
    design_md = property(lambda self: self.root / DESIGN_MD)
    design_csv = property(lambda self: self.root / DESIGN_CSV)

    @staticmethod
    def simulation(output, which: str) -> "ResultFolder":
        """<output>/simulate_<which>/: the default folder of `tcsim simulate --curve WHICH`."""
        return ResultFolder(Path(output) / f"{SIMULATION}{which}")

    @staticmethod
    def run_name(label: str) -> str:
        """runs/<label> as a journal records a reused run."""
        return f"{RUNS_FOLDER}/{label}"

    def run(self, label: str, case: str = "") -> Path:
        """runs/<label>/ (a case's: runs/<label>/<case>/)."""
        folder = self.root / RUNS_FOLDER / label
        return folder / case if case else folder

    def route(self, name: str) -> "ResultFolder":
        """The folder of a multi-route study's route."""
        return ResultFolder(self.root / name)

    # checks (they read only: a refused request leaves the folder as it was)
    def check(self, fingerprint: str):
        """Refuse a folder that is not a folder, or whose journals belong to a study with
        other settings (JournalMismatch)."""
        check_folder(self.root)
        for parent in list(self.root.absolute().parents)[:3]:  # runs/<label>/<case> of another
            if (parent / JOURNAL).is_file():
                raise StudyError([(str(self.root), "output (--out)", f"lies inside the result "
                                   f"folder {parent} of another study (its {JOURNAL}); name a "
                                   "folder outside it")])
        check_journal(self.journal, fingerprint, EVALUATIONS)
        check_journal(self.cases_journal, fingerprint, CASES)

    def check_run_folder(self):
        """Refuse, as the folder of single runs, a folder that holds a study's results."""
        check_folder(self.root)
        found = [name for name in STUDY_FILES if (self.root / name).exists()]
        if found:
            raise StudyError([(str(self.root), "output (--out)", f"holds a study's results "
                               f"({', '.join(found)}): simulate writes a run folder; name another "
                               "one (the default is <output>/simulate_<curve>)")])

    # writers
    def write_models(self, study, cases) -> dict:
        """models/: the study's vehicle.yaml and track.yaml and
        each case's own vehicle or track file (as vehicle_<its name>.yaml, ...), each with its
        bases merged in and the profile files it names copied beside it; returns {(key,
        source file): file}."""
        from tcsim.model.parameters import resolved_parameters
        folder = self.models
        names = {("vehicle", study.vehicle_path): "vehicle.yaml",
                 ("track", study.track_path): "track.yaml"}
        for case in cases:
            for key in ("vehicle", "track"):
                source = getattr(case, f"{key}_path")
                if (key, source) not in names:
                    names[(key, source)] = _free_name(f"{key}_{source.stem}.yaml",
                                                      names.values())
        resolved = {k: resolved_parameters(k[1], k[0]) for k in names}
        folder.mkdir(parents=True, exist_ok=True)  # every file read: now write
        files = {}
        for (key, source), data in resolved.items():
            contact = data.get("contact", {})
            for name in ("wheel_profile", "rail_profile"):
                if Path(str(contact.get(name, ""))).is_absolute():
                    contact[name] = _copy_profile(Path(contact[name]), folder)
            files[(key, source)] = folder / names[(key, source)]
            write_atomic(files[(key, source)],
                         f"# {key} file of study '{study.name}', resolved from {source}\n"
                         + yaml.safe_dump(data, sort_keys=False))
        return files

    def read_models(self, study) -> dict:
        """{(key, file): file} of the folder's resolved study (read from its resolved.yaml):
        its and its cases' vehicle and track files, already the folder's models/ (as
        write_models returns them, so that new runs name them)."""
        files = {(key, getattr(c, f"{key}_path")) for c in [study, *study.cases]
                 for key in ("vehicle", "track")}
        outside = sorted(str(f) for _, f in files
                         if not Path(f).resolve().is_relative_to(self.models.resolve()))
        if outside:
            raise ResultFileError(f"{self.resolved}: names model files outside {self.models} "
                                  f"({', '.join(outside)}): not this folder's resolved study")
        return {k: Path(k[1]) for k in files}

    def write_resolved(self, study, cases, files: dict):
        """resolved.yaml: the study as it resolved, naming the folder's own copies of its
        vehicle and track files (models/), so that the folder can move."""
        rel = {k: path.relative_to(self.root).as_posix() for k, path in files.items()}
        changes = {key: rel[(key, getattr(study, f"{key}_path"))] for key in ("vehicle", "track")}
        if cases:
            changes["cases"] = [dict(c.to_dict(), vehicle=rel[("vehicle", c.vehicle_path)],
                                     track=rel[("track", c.track_path)]) for c in cases]
        write_atomic(self.resolved, study.resolved_yaml(output=None, **changes))

    def write_best(self, best: dict, keep_wall_time: bool = False):
        """best.json (its units table added); ``keep_wall_time``: the wall time stays that of
        the first run (a rerun that simulated nothing)."""
        best["units"] = best_units(best)
        if keep_wall_time:
            best["wall_time"] = read_if_complete(self.best).get("wall_time", best["wall_time"])
        write_atomic(self.best, dumps(best) + "\n")

    def copy_run(self, source: str, label: str):
        """runs/<source>/ copied as the run labelled ``label`` (with cases: each case's folder
        too)."""
        _copy_run(self.run(source), self.run(label), label)

    # readers
    def load_runs(self) -> dict:
        """{label: (run.json content, time series or None)} of the reference runs present."""
        runs = {}
        for label in RUNS:
            info_path = self.run(label) / RUN
            if info_path.exists():
                info = read_json(info_path)
                # a multi-case study's run.json names its reference case's time series
                ts_path = info_path.parent / info.get("timeseries", timeseries.FILENAME)
                if not isinstance(info.get("timeseries", ""), str):
                    raise ResultFileError(f"{info_path}: its timeseries is not a file name")
                series = timeseries.read(ts_path) if ts_path.exists() else None
                lacking = [c for c in ("t", "s") if series is not None and c not in series]
                if lacking:
                    raise ResultFileError(f"{ts_path}: not a run's time series (it lacks the "
                                          f"columns {', '.join(lacking)})")
                runs[label] = (info, series)
        return runs

def write_run(folder: Path, info: dict):
    """A run's run.json (the folder created)."""
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / RUN, dumps(info) + "\n")


def reused_run(folder: Path, curve, speed: float, fingerprint: str):
    """(run.json content, time series) a run folder holds for this curve, speed and study,
    or None (a damaged run.json: None, the run is simulated again)."""
    if folder is None or not (folder / RUN).exists():
        return None
    info = read_if_complete(folder / RUN)
    if (info.get("study") != fingerprint
            or not geometry.holds_curve(info, curve)
            or info.get("l0") != curve.l0 or info.get("speed") != speed):
        return None
    ts_path = folder / timeseries.FILENAME
    return info, timeseries.read(ts_path) if ts_path.exists() else None


def check_folder(out: Path):
    """Refuse an output folder that is a file or a symbolic link to nothing."""
    out = Path(out)
    if out.is_symlink() and not out.exists():
        raise StudyError([(str(out), "output (--out)", f"is a symbolic link to {os.readlink(out)}, "
                           "which does not exist; create its target or name another folder")])
    if out.exists() and not out.is_dir():
        raise StudyError([(str(out), "output (--out)", "is a file, not a folder; name a folder "
                           "(it is created) with --out or the study's output key")])


# -- run.json and best.json ----------------------------------------------------------------------

def coefficients_json(curve) -> dict:
    """{"A5": A_5, ...} of a curve, as stored in run.json, best.json and the journal
    (tcsim.geometry.coefficient_names)."""
    return geometry.coefficient_names(curve.coefficients)


def curve_of(run: dict):
    """The curve stored in a run.json or best.json (a TransitionCurve or a FamilyCurve)."""
    return geometry.curve_from_record(run)


def route_arguments(study, s0: float) -> dict:
    """Keyword arguments of geometry.Route besides the curve (run.json's route)."""
    r = study.route_data
    args = {k: r[k] for k in ("straight_length", "arc_length", "run_out", "reverse",
                              "cant_pivot")}
    return dict(args, s0=s0)


def run_record(study, fingerprint: str, label: str, curve, case, route, value, status, reason,
               wall, safety, s0: float) -> dict:
    """run.json of one simulation of a curve (case: its Case, whose speed it ran at)."""
    criterion = study.criterion_for(case)
    info = {"label": label, **geometry.curve_record(curve), "QF": value, "status": status,
            "reason": reason, "criterion": criterion.name if criterion is not None else None,
            "objective": study.objective.settings.to_dict(),
            "qf_stretch": list(study.objective.stretch(route)),
            "tc": [route.tc_start, route.tc_end], "speed": case.speed,
            "route": route_arguments(study, s0), "wall_time": wall, "study": fingerprint,
            "safety_conditions": safety}
    if case.name:
        info["case"] = case.name
    return info


def aggregate_run_record(study, label: str, infos: dict, record: dict) -> dict:
    """run.json of a curve over the cases (infos: {case: its run.json}; record: the
    aggregate's evaluation record): the aggregate criterion, each case's value and status, and
    the reference case (the counting one nearest the route's speed) whose time series the
    figures show."""
    reference = min((c for c in study.cases if c.counts),
                    key=lambda c: abs(c.speed - study.speed)).name
    info = dict(infos[reference], label=label, QF=record["QF"], status=record["status"],
                reason=record["reason"], speed=study.speed,
                wall_time=sum(i["wall_time"] for i in infos.values()),
                safety_conditions=record.get("constraints"), reference_case=reference,
                timeseries=f"{reference}/{timeseries.FILENAME}",
                aggregate=study.objective.aggregate,
                cases={c.name: {"speed_kmh": c.speed_kmh, "weight": c.weight,
                                **{k: infos[c.name][k] for k in ("QF", "status", "reason")}}
                       for c in study.cases})
    for key in ("case", "vehicle", "track"):
        info.pop(key, None)
    return info


def best_record(study, conditions, initial: dict, parabola: dict, records: list, wall: float,
                optimum=None, value=None, best_run=None, best_evaluation=None,
                cases_values=None) -> dict:
    """best.json before the search's own figures (evaluations, stop reason): the optimum
    (its curve, its value, the run of it and the journal's record number), or with ``optimum``
    None, a study in which no curve was admissible: what was tried, the number of evaluations
    of each status and their reasons."""
    curve = optimum if optimum is not None else study.start
    best = {
        "name": study.name, "criterion": study.criterion, "degree": curve.degree,
        "R": curve.R, "H": curve.H, "l0": curve.l0, "speed_kmh": kmh(study.speed),
        "a_lim": study.route_data["a_lim"], "idz": study.idz,
    }
    if optimum is None:
        failed = [r for r in records if r["status"] != "ok"]
        best.update(
            admissible=False, message="no admissible curve was found: every evaluation "
            "derailed, failed or broke the conditions",
            statuses={s: sum(r["status"] == s for r in records)
                      for s in sorted({r["status"] for r in records})},
            reasons=sorted({r["reason"] for r in failed}), coefficients=None, formula=None,
            QF=None, QF_best_run=None)
    else:
        best.update(coefficients=coefficients_json(optimum), formula=optimum.formula(),
                    QF=value, QF_best_run=best_run["QF"])
    best.update(
        QF_initial=initial["QF"], QF_parabola=parabola["QF"], parabola_l0=parabola["l0"],
        ratio_initial=_ratio(value, initial["QF"]), ratio_parabola=_ratio(value, parabola["QF"]),
        journal_records=len(records), best_evaluation=best_evaluation,
        objective=study.objective.settings.to_dict(), conditions=conditions.to_dict(),
        initial_curve=coefficients_json(study.start), wall_time=wall, versions=versions())
    if optimum is None:
        return best
    best["admissible"] = True
    if study.start is not study.initial:  # a family: the start is the polynomial nearest it
        best["initial_family"] = geometry.curve_record(study.initial)
    if study.cases:
        best.update({"aggregate": study.objective.aggregate,
                     "relative": study.objective.relative,
                     "cases": [c.to_dict() for c in study.cases],
                     "QF_cases": cases_values or {n: c["QF"] for n, c in
                                                  best_run["cases"].items()},
                     "QF_cases_initial": {n: c["QF"] for n, c in initial["cases"].items()},
                     "QF_cases_parabola": {n: c["QF"] for n, c in parabola["cases"].items()}})
    return best


# best.json's numbers and their units ("criterion": the unit of the study's criterion)
_BEST_UNITS = {"R": "m", "H": "m", "l0": "m", "parabola_l0": "m", "speed_kmh": "km/h",
               "a_lim": "m/s^2", "wall_time": "s", "cg_height": "m", "s0": "m"}
_BEST_CRITERION = ("QF", "QF_best_run", "QF_initial", "QF_parabola", "QF_cases",
                   "QF_cases_initial", "QF_cases_parabola")
_BEST_COUNTS = ("degree", "idz", "ratio_initial", "ratio_parabola", "journal_records",
                "best_evaluation", "evaluations", "new_evaluations", "outer_iterations")


def best_units(best: dict) -> dict:
    """{key: unit} of best.json's numbers (``-`` for a ratio or a count; a relative
    objective's aggregates are ratios, its cases' values are not)."""
    unit = CRITERION_UNITS.get(best.get("criterion"), "?")
    units = {k: u for k, u in _BEST_UNITS.items() if k in best}
    units.update({k: unit for k in _BEST_CRITERION if k in best})
    if best.get("relative"):
        units.update({k: "-" for k in _BEST_CRITERION
                      if k in best and not k.startswith("QF_cases")})
    units.update({k: "-" for k in _BEST_COUNTS if k in best})
    return units


def named_curve(study, which: str) -> geometry.TransitionCurve:
    """A study's initial curve, its optimum (from best.json), its parabola or a family of
    practice at its own length; raises FileNotFoundError when there is no best.json yet."""
    if which == "initial":
        return study.initial
    if which == "parabola":
        return study.parabola()
    if which in geometry.FAMILIES:
        return study.family(which)
    if which == "best":
        best_path = ResultFolder(study.output).best
        if not best_path.exists():
            raise FileNotFoundError(f"{best_path}: no {BEST} yet; run the study first")
        best = read_json(best_path, "curve")
        if best["coefficients"] is None:
            raise StudyError([(str(best_path), "admissible", best.get("message", "no optimum"))])
        try:
            return curve_of(best)
        except (TypeError, ValueError) as exc:
            raise ResultFileError(f"{best_path}: its optimum is not a curve ({exc}); delete it "
                                  "and run the study again") from None
    raise ValueError(f"curve must be one of {', '.join(NAMED_CURVES)}, got {which!r}")


# -- reading result files back ---------------------------------------------------------------

_NUMBER, _TEXT, _MAPPING = "number", "text", "mapping"
# what report, view, simulate --curve best and the runner read of each result file
SHAPES = {
    BEST: {"name": _TEXT, "criterion": _TEXT, "degree": (_NUMBER, None), "R": _NUMBER,
           "H": _NUMBER, "l0": _NUMBER, "speed_kmh": _NUMBER,
           "coefficients": (_MAPPING, None), "QF": (_NUMBER, None),
           "QF_initial": (_NUMBER, None), "QF_parabola": (_NUMBER, None),
           "evaluations": _NUMBER},
    # a family of practice (tcsim.geometry.record) has no degree and no coefficients
    RUN: {"label": _TEXT, "degree": (_NUMBER, None), "R": _NUMBER, "H": _NUMBER,
          "l0": _NUMBER, "coefficients": (_MAPPING, None), "QF": (_NUMBER, None), "status": _TEXT,
          "speed": _NUMBER, "route": _MAPPING},
    "summary.json": {"status": _TEXT},
    # a curve alone (best.json read for its optimum: simulate, compare, export --curve best)
    "curve": {"degree": (_NUMBER, None), "R": _NUMBER, "H": _NUMBER, "l0": _NUMBER,
              "coefficients": (_MAPPING, None)},
}


def _fits(value, kind) -> bool:
    if isinstance(kind, tuple):
        return any(_fits(value, k) for k in kind)
    if kind is None:
        return value is None
    if kind == _NUMBER:
        return (isinstance(value, (int, float)) and not isinstance(value, bool)
                and math.isfinite(value))
    if kind == _MAPPING:
        return isinstance(value, dict) and all(
            not isinstance(v, (int, float)) or isinstance(v, bool) or math.isfinite(v)
            for v in value.values())
    return isinstance(value, str)


def read_json(path, shape: str | None = None) -> dict:
    """The content of a JSON result file; raises ResultFileError if it is damaged, not a
    JSON object, or (shape: a name of SHAPES, default the file's own name if it is one) lacks
    a key the readers need or holds a value of the wrong kind there (NaN and inf included)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ResultFileError(f"{path}: not a complete JSON file ({exc}); delete it and run "
                              "the study again, which derives it anew") from None
    if not isinstance(data, dict):
        raise ResultFileError(f"{path}: not a result file (a JSON {type(data).__name__}, not "
                              "an object of keys); delete it and run again")
    table = SHAPES.get(shape or path.name, {})
    for key, kind in table.items():
        if key not in data or not _fits(data[key], kind):
            what = "lacks the key" if key not in data else "holds a wrong value at"
            got = "" if key not in data else f": {_brief(data[key])}"
            raise ResultFileError(f"{path}: not a complete {shape or path.name} ({what} "
                                  f"{key!r}{got}); delete it and run again, which derives it "
                                  "anew")
    return data


def read_if_complete(path: Path) -> dict:
    """A result file's content; {} when it is missing or damaged (it is derived anew)."""
    try:
        return read_json(path)
    except (FileNotFoundError, ResultFileError):
        return {}


def _brief(value) -> str:
    from tcsim.config import brief
    return brief(value)


def model_file(run_folder, info: dict, key: str) -> Path:
    """The vehicle or track file a run.json names (relative to the run's folder)."""
    return (Path(run_folder) / info[key]).resolve()


def versions() -> dict:
    import numpy
    import scipy

    import tcsim
    out = {"tcsim": tcsim.__version__, "numpy": numpy.__version__, "scipy": scipy.__version__,
           "python": platform.python_version()}
    try:
        import exudyn
        out["exudyn"] = exudyn.__version__
    except ImportError:
        out["exudyn"] = None
    return out


# -- helpers ------------------------------------------------------------------------------------

def _copy_run(source: Path, folder: Path, label: str):
    folder.mkdir(parents=True, exist_ok=True)
    # run.json last: a kill during the copy leaves a folder that is not taken for the run
    for path in sorted(source.iterdir(), key=lambda p: p.name == RUN):
        if path.is_dir():
            _copy_run(path, folder / path.name, label)
        elif path.name == RUN:
            write_atomic(folder / path.name, dumps(dict(read_json(path), label=label)) + "\n")
        else:
            with atomic_path(folder / path.name) as tmp:
                shutil.copy2(path, tmp)


def _free_name(name: str, taken) -> str:
    """name, or name with _2, _3, ... before its suffix, whichever is not taken."""
    stem, suffix = Path(name).stem, Path(name).suffix
    k = 1
    while name in taken:
        k += 1
        name = f"{stem}_{k}{suffix}"
    return name


def _copy_profile(source: Path, folder: Path) -> str:
    """Copy a profile file into folder under its own name (or a free one, if another file of
    that name is there already); returns the name."""
    taken = {p.name for p in folder.iterdir() if not filecmp.cmp(p, source, shallow=False)}
    name = _free_name(source.name, taken)
    if not (folder / name).exists():
        with atomic_path(folder / name) as tmp:
            shutil.copy2(source, tmp)
    return name


def _ratio(a, b):
    return a / b if a is not None and b not in (None, 0) else None
