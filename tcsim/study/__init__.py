"""Study files, the optimization runner, journal, figures, report and CLI (``tcsim``).

The names below are imported when first used, so that the command line starts quickly.
"""

from importlib import import_module

_EXPORTS = {"MultiStudy": "tcsim.study.study", "Study": "tcsim.study.study",
            "StudyError": "tcsim.study.errors", "StudyResult": "tcsim.study.runner",
            "load_study": "tcsim.study.schema", "run": "tcsim.study.runner"}
__all__ = list(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'tcsim.study' has no attribute {name!r}")
