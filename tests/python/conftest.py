"""Fixtures of the Python tests: the package from the build tree, the project's own data, the
shared recorded data when it is there (tests that need it skip with a message otherwise), and
the map-build binary of the same build, the C++ reference the Python maps must equal."""

import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("RANGEMAP_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
TUM_FOLDER = SOURCE_DIR / "data" / "tum_rgbd_fr1_rpy_10"
MRPT_DATA = SOURCE_DIR / "data" / "mrpt"
SHARED_DATA = SOURCE_DIR.parent / "shared" / "data"


@pytest.fixture(scope="session")
def rm():
    import rangemap

    return rangemap


@pytest.fixture(scope="session")
def tum_folder():
    return str(TUM_FOLDER)


@pytest.fixture(scope="session")
def mrpt_data():
    return MRPT_DATA


@pytest.fixture(scope="session")
def shared_data():
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared recorded data not found at {SHARED_DATA}")
    return SHARED_DATA


@pytest.fixture(scope="session")
def map_build():
    """Runs the map-build binary of this build; returns its completed process."""
    binary = os.environ.get("RANGEMAP_MAP_BUILD")
    if not binary or not os.path.exists(binary):
        pytest.skip("map-build binary not given (RANGEMAP_MAP_BUILD)")

    def run(*args):
        done = subprocess.run([binary, *map(str, args), "--quiet"], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done

    return run
