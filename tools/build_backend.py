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
def _out_of_tree():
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


def _absolute(path):
    return None if path is None else os.path.abspath(path)


def get_requires_for_build_wheel(config_settings=None):
    with _out_of_tree():
        return _setuptools.get_requires_for_build_wheel(config_settings)


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    target = _absolute(metadata_directory)
    with _out_of_tree():
        return _setuptools.prepare_metadata_for_build_wheel(target, config_settings)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    target, metadata = _absolute(wheel_directory), _absolute(metadata_directory)
    with _out_of_tree():
        return _setuptools.build_wheel(target, config_settings, metadata)


def get_requires_for_build_sdist(config_settings=None):
    with _out_of_tree():
        return _setuptools.get_requires_for_build_sdist(config_settings)


def build_sdist(sdist_directory, config_settings=None):
    target = _absolute(sdist_directory)
    with _out_of_tree():
        return _setuptools.build_sdist(target, config_settings)


# editable: in place
get_requires_for_build_editable = _setuptools.get_requires_for_build_editable
prepare_metadata_for_build_editable = _setuptools.prepare_metadata_for_build_editable
build_editable = _setuptools.build_editable
