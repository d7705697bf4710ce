"""`cmake --install --component python` puts a whole, importable package into the interpreter's site folder."""

import os
import pathlib
import subprocess
import sys

import pytest


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The site folder of a `cmake --install --component python` into a fresh prefix."""
    build_dir, site = os.environ.get("RANGEMAP_BUILD_DIR"), os.environ.get("RANGEMAP_PYTHON_INSTALL_DIR")
    if not build_dir or not site:
        pytest.skip("RANGEMAP_BUILD_DIR / RANGEMAP_PYTHON_INSTALL_DIR not given (run through ctest)")
    prefix = tmp_path_factory.mktemp("prefix")
    done = subprocess.run(["cmake", "--install", build_dir, "--component", "python", "--prefix", str(prefix)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return prefix / site


def run_installed(site, probe, *args):
    """Runs `probe` in a python that sees only the installed package (no build tree, no module overrides)."""
    drop = ("PYTHONPATH", "RANGEMAP_VDB_MODULE", "RANGEMAP_PREVIEW_MODULE")
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env["PYTHONPATH"] = str(site)
    done = subprocess.run([sys.executable, "-c", probe, *args], capture_output=True, text=True, env=env, cwd=site)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_installed_package_imports(installed):
    package = installed / "rangemap"
    assert {"__init__.py", "_rangemap.pyi", "py.typed", "o3d.py"} <= {p.name for p in package.iterdir()}
    out = run_installed(installed, "import rangemap; m = rangemap.VoxelMap(); print(rangemap.__file__, m.resolution)")
    path, resolution = out.split()
    assert pathlib.Path(path).is_relative_to(installed) and float(resolution) == 0.1


def test_installed_package_loads_its_own_modules(installed, tmp_path):
    """.vdb files and previews load their modules (maps_io's dlopen) from the package, not the build tree."""
    probe = "\n".join([
        "import pathlib, sys, numpy as np, rangemap",
        "m = rangemap.VoxelMap()",
        "m.insertPointCloud(np.array([[1, 0, 0], [1, 1, 0.5]], np.float32), [0, 0, 0])",
        "rangemap.io.write(m, sys.argv[1] + '/map.vdb')",
        "rangemap.io.write(m, sys.argv[1] + '/map.png')",
        "maps = pathlib.Path('/proc/self/maps').read_text().splitlines()",
        "print('\\n'.join(sorted({line.split()[-1] for line in maps if 'librangemap_' in line})))",
    ])
    loaded = [pathlib.Path(p) for p in run_installed(installed, probe, str(tmp_path)).split()]
    assert sorted(p.name for p in loaded) == ["librangemap_preview.so", "librangemap_vdb.so"]
    assert all(p.is_relative_to(installed) for p in loaded), loaded
    assert (tmp_path / "map.vdb").stat().st_size > 0
    assert (tmp_path / "map.png").read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
