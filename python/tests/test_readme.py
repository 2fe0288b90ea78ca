"""The README's Python snippet, run as written (in a scratch folder beside the examples), gives the
array of `coco eval` with the same flags, bit for bit."""

import re
import subprocess
import sys

import numpy as np

from conftest import REPO, same_bits


def readme_snippet():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text.split("## Python", 1)[1]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.DOTALL)
    assert blocks, "README.md has no ```python block under ## Python"
    return blocks[0]


def test_readme_snippet_equals_coco_eval(tmp_path, run_coco):
    snippet = readme_snippet()
    assert len(snippet.strip().splitlines()) == 5
    (tmp_path / "examples").symlink_to(REPO / "examples")
    completed = subprocess.run(
        [sys.executable, "-c", snippet], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.strip() == "(300, 300) 1.0"
    theirs = tmp_path / "testbed.npy"
    run_coco(
        "eval", "examples/testbed/testbed.coco", "--map", "examples/testbed/testbed.geojson",
        "--set", "velocity(z) ~ normal(0.7, 0.1).", "-o", theirs,
    )
    assert same_bits(np.load(tmp_path / "testbed_py.npy"), np.load(theirs))
