"""The build backend of pyproject.toml: setuptools, run on a copy of the source tree.

setuptools writes build/ and tcsim.egg-info/ into the folder it builds from, so a plain
``pip install .`` (or ``python -m build``) would leave them in the user's clone. Here every
hook of a wheel or an sdist runs setuptools in a temporary copy of the tree (without the version
control, result and cache folders), which is removed afterwards. Editable installs
(``pip install -e .``) build in place, as they must: the installed package is the tree itself.
"""

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from setuptools import build_meta as _setuptools

ROOT = Path(__file__).resolve().parent.parent
# not part of a build: version control, results, caches, earlier builds, environments
_SKIP = shutil.ignore_patterns(".git", ".ci", "output", "build", "dist", "*.egg-info",
                               "__pycache__", ".pytest_cache", ".cache", ".venv", ".ruff_cache")


@contextmanager
def _copy_of_the_tree():
    """The working directory set to a temporary copy of the tree for the block."""
    here = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="tcsim-build-") as tmp:
        copy = Path(tmp) / "src"
        shutil.copytree(ROOT, copy, ignore=_SKIP)
        os.chdir(copy)
        try:
            yield
        finally:
            os.chdir(here)


def _out_of_tree(hook):
    """A setuptools hook run in a copy of the tree; its folder arguments (the only strings
    among them) made absolute first, so that they still name the caller's folders."""
    def run(*args, **kwargs):
        args = [os.path.abspath(a) if isinstance(a, str) else a for a in args]
        kwargs = {k: os.path.abspath(a) if isinstance(a, str) else a for k, a in kwargs.items()}
        with _copy_of_the_tree():
            return hook(*args, **kwargs)
    run.__name__ = hook.__name__
    return run


get_requires_for_build_wheel = _out_of_tree(_setuptools.get_requires_for_build_wheel)
prepare_metadata_for_build_wheel = _out_of_tree(_setuptools.prepare_metadata_for_build_wheel)
build_wheel = _out_of_tree(_setuptools.build_wheel)
get_requires_for_build_sdist = _out_of_tree(_setuptools.get_requires_for_build_sdist)
build_sdist = _out_of_tree(_setuptools.build_sdist)

# editable: in place
get_requires_for_build_editable = _setuptools.get_requires_for_build_editable
prepare_metadata_for_build_editable = _setuptools.prepare_metadata_for_build_editable
build_editable = _setuptools.build_editable
