"""Shared fixtures: the repository's examples and the `coco` binary the numbers are compared with.

The binary is `$COCO_BIN`, else `target/{debug,release}/coco` under `$CARGO_TARGET_DIR` or the
repository (CI sets COCO_BIN to the binary `cargo test` just built). Without one the tests that compare
with the CLI fail with the command to build it: a comparison that is not made is not a pass.
"""

import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
TESTBED = EXAMPLES / "testbed"


def _find_coco():
    candidates = []
    if os.environ.get("COCO_BIN"):
        candidates.append(pathlib.Path(os.environ["COCO_BIN"]))
    for target in filter(None, [os.environ.get("CARGO_TARGET_DIR"), str(REPO / "target")]):
        for profile in ("debug", "release"):
            candidates.append(pathlib.Path(target) / profile / "coco")
    for candidate in candidates:
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return candidate
    return None


@pytest.fixture(scope="session")
def coco_bin():
    found = _find_coco()
    if found is None:
        pytest.fail("no coco binary: run `cargo build -p coco-cli` or set COCO_BIN")
    return found


@pytest.fixture(scope="session")
def run_coco(coco_bin):
    """Runs the CLI and returns the completed process (stdout and stderr as text)."""

    def run(*args, check=True):
        completed = subprocess.run(
            [str(coco_bin), *map(str, args)], capture_output=True, text=True, cwd=REPO
        )
        if check and completed.returncode != 0:
            raise AssertionError(f"coco {' '.join(map(str, args))} failed:\n{completed.stderr}")
        return completed

    return run


@pytest.fixture(scope="session")
def cli_landscape(run_coco, tmp_path_factory):
    """`coco eval` into a .npy, loaded: the reference a Python landscape must equal bit for bit."""
    folder = tmp_path_factory.mktemp("cli")
    counter = iter(range(1_000_000))

    def evaluate(program, map_path, *flags):
        out = folder / f"landscape{next(counter)}.npy"
        run_coco("eval", program, "--map", map_path, *flags, "-o", out)
        return np.load(out)

    return evaluate


def same_bits(a, b):
    """Equal shape, dtype and every bit (NaN included), not merely close."""
    a = np.ascontiguousarray(a)
    b = np.ascontiguousarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()
