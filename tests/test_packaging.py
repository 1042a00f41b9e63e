"""A plain build (pip install ., python -m build) leaves nothing in the source tree: the build
backend (tools/build_backend.py) runs setuptools on a copy of it."""

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _generated():
    return {p.name for p in ROOT.iterdir() if p.name in ("build", "dist") or p.suffix == ".egg-info"}


@pytest.mark.slow
def test_a_wheel_builds_out_of_the_tree_with_the_data_files(tmp_path):
    before = _generated()
    # what pip install . does first: the wheel, in an isolated build environment
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path),
                    str(ROOT)], capture_output=True, text=True, check=True)
    [wheel] = tmp_path.glob("tcsim-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"tcsim/study/cli.py", "tcsim/studies/smoke.yaml", "tcsim/contact/data/kalker_table_e3.csv",
            "tcsim/vehicle_models/freight_2axle.yaml"} <= names
    assert _generated() == before  # no build/, dist/ or tcsim.egg-info/ made by the build
