"""`cmake --install` puts an importable package into the interpreter's site folder."""

import os
import pathlib
import subprocess
import sys

import pytest


def test_installed_package_imports(tmp_path):
    build_dir, site = os.environ.get("RANGEMAP_BUILD_DIR"), os.environ.get("RANGEMAP_PYTHON_INSTALL_DIR")
    if not build_dir or not site:
        pytest.skip("RANGEMAP_BUILD_DIR / RANGEMAP_PYTHON_INSTALL_DIR not given (run through ctest)")
    done = subprocess.run(["cmake", "--install", build_dir, "--component", "python", "--prefix", str(tmp_path)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    package = tmp_path / site / "rangemap"
    assert {"__init__.py", "_rangemap.pyi", "py.typed", "o3d.py"} <= {p.name for p in package.iterdir()}
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(tmp_path / site)
    probe = "import rangemap; m = rangemap.VoxelMap(); print(rangemap.__file__, m.resolution)"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    path, resolution = done.stdout.split()
    assert pathlib.Path(path).is_relative_to(tmp_path) and float(resolution) == 0.1
