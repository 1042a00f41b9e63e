"""tcsim: railway transition-curve optimization by full vehicle-track dynamics on Exudyn.

The names below are imported when first used (the simulation brings in Exudyn and numba)::

    import tcsim
    study = tcsim.load_study("smoke", optimizer={"i_lim": 2})   # a built-in study, changed
    result = tcsim.run(study)                 # nothing written (study.run() is the same)
    result.QF, result.QF_initial, result.coefficients
"""

from importlib import import_module

__version__ = "0.1.0"

_EXPORTS = {
    "run": "tcsim.study.runner", "load_study": "tcsim.study.schema",
    "Study": "tcsim.study.study",
    "MultiStudy": "tcsim.study.study", "StudyResult": "tcsim.study.runner",
    "StudyError": "tcsim.study.errors", "ConfigError": "tcsim.config",
    "ArgumentError": "tcsim.config", "ResultFileError": "tcsim.atomic",
    "simulate": "tcsim.simulate", "Scenario": "tcsim.simulate",
    "SimulationResult": "tcsim.simulate",
    "SimulationSettings": "tcsim.simulate",
    "load_vehicle": "tcsim.model.parameters", "load_track": "tcsim.model.parameters",
    "Route": "tcsim.geometry", "TransitionCurve": "tcsim.geometry",
    "standard_curve": "tcsim.geometry", "TABLE2": "tcsim.geometry",
}
__all__ = ["__version__", *_EXPORTS]


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'tcsim' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
