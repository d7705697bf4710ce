"""The example script in examples/python runs and writes what it says."""

import os
import subprocess
import sys

from conftest import SOURCE_DIR


def test_build_map_example(tum_folder, tmp_path):
    script = SOURCE_DIR / "examples" / "python" / "build_map.py"
    done = subprocess.run([sys.executable, str(script), tum_folder, str(tmp_path)], capture_output=True, text=True,
                          env=dict(os.environ), timeout=300)
    assert done.returncode == 0, done.stderr
    assert "10 frames" in done.stdout and "first hit along" in done.stdout
    assert (tmp_path / "map.bt").read_bytes().startswith(b"# Octomap OcTree binary file")
    assert (tmp_path / "map.ply").read_bytes().startswith(b"ply\n")
