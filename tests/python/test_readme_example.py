"""The README's Python example runs as written (from a folder that has the project's data/)."""

import os
import re

import numpy as np

from conftest import SOURCE_DIR


def test_readme_python_example(tmp_path, monkeypatch):
    readme = (SOURCE_DIR / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Python", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) <= 12
    os.symlink(SOURCE_DIR / "data", tmp_path / "data")
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(code, "README.md (Python example)", "exec"), scope)
    assert (tmp_path / "map.bt").read_bytes().startswith(b"# Octomap OcTree binary file")
    p = scope["p"]
    known = ~np.isnan(p)
    assert p.shape == (1_000_000,) and 0 < known.sum() < p.size and ((p[known] > 0) & (p[known] < 1)).all()
    assert scope["octree"].leafCount() > 1000
