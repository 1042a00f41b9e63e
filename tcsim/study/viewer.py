"""Open Exudyn's SolutionViewer on the solution file of a run folder.

The viewer needs the system that wrote the file: it is rebuilt from the folder's run.json
(curve, route, speed, and the vehicle and track files relative to the run's folder: a moved
result folder still works) and summary.json (the body's start position).
"""

from __future__ import annotations

from pathlib import Path


def rebuild(folder: Path):
    """The VehicleTrackSystem of a run folder."""
    from tcsim.atomic import ResultFileError
    from tcsim.geometry import Route
    from tcsim.model.assembly import VehicleTrackSystem
    from tcsim.model.parameters import load_track, load_vehicle
    from tcsim.study.folder import RUN, curve_of, model_file, read_json

    info_path, summary_path = folder / RUN, folder / "summary.json"
    for path in (info_path, summary_path):
        if not path.exists():
            raise FileNotFoundError(f"{path}: missing; a solution file is viewed from its run "
                                    "folder (runs/<label>/ or the simulate command's --out)")
    info, summary = read_json(info_path), read_json(summary_path)
    if "cases" in info:
        raise ResultFileError(f"{info_path}: the run of several cases; view the solution file "
                              "in one case's folder (" + ", ".join(info["cases"]) + ")")
    if not isinstance(summary.get("s_start"), (int, float)) or not all(
            isinstance(info.get(k), str) for k in ("vehicle", "track")):
        raise ResultFileError(f"{folder}: run.json or summary.json lacks what the viewer needs "
                              "(vehicle, track, s_start); simulate the run again")
    try:
        route = Route(curve_of(info), **info["route"])
    except (TypeError, ValueError) as exc:
        raise ResultFileError(f"{info_path}: its curve or route cannot be built ({exc}); "
                              "simulate the run again") from None
    return VehicleTrackSystem(route, load_vehicle(model_file(folder, info, "vehicle")),
                              load_track(model_file(folder, info, "track")), info["speed"],
                              summary["s_start"])


def view(solution_file):
    """Rebuild the run's system and open the SolutionViewer on ``solution_file``."""
    from exudyn.interactive import SolutionViewer
    from exudyn.utilities import LoadSolutionFile

    solution_file = Path(solution_file)
    system = rebuild(solution_file.resolve().parent)
    SolutionViewer(system.mbs, LoadSolutionFile(str(solution_file), verbose=False))
