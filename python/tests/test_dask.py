"""The Dask example (examples/dask/fan_out.py) on a LocalCluster equals the single-process landscape,
bit for bit, and its GeoTIFF equals `coco eval`'s. Runs only when dask.distributed is installed; the
skip says so (`pytest -rs`)."""

import importlib
import subprocess
import sys

import pytest

import coco
from conftest import EXAMPLES, REPO, TESTBED, same_bits

distributed = pytest.importorskip(
    "dask.distributed", reason="dask[distributed] is not installed: pip install 'dask[distributed]'"
)

EXAMPLE = EXAMPLES / "dask" / "fan_out.py"
PROGRAM = TESTBED / "testbed.coco"
MAP = TESTBED / "testbed.geojson"


def load_example():
    """Imports the example as a module the worker processes can import too (they inherit sys.path)."""
    if str(EXAMPLE.parent) not in sys.path:
        sys.path.insert(0, str(EXAMPLE.parent))
    return importlib.import_module("fan_out")


@pytest.fixture(scope="module")
def client():
    load_example()
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with distributed.Client(cluster) as client:
        yield client
    cluster.close()


def test_fanned_out_tiles_equal_the_single_process_landscape(client):
    fan_out = load_example()
    options = dict(grid=(53, 37), samples=5, seed=11)
    single = coco.Program(PROGRAM).landscape(MAP, **options)
    for tiles in (1, 4, 37):
        fanned = fan_out.fan_out(client, PROGRAM, MAP, tiles, **options)
        assert same_bits(fanned, single), tiles
    fast = "velocity(z) ~ normal(0.9, 0.1)."
    fanned = fan_out.fan_out(client, PROGRAM, MAP, 3, set=fast, **options)
    assert same_bits(fanned, coco.Program(PROGRAM).landscape(MAP, set=fast, **options))
    assert not same_bits(fanned, single)


def test_the_example_writes_the_geotiff_of_coco_eval(tmp_path, run_coco):
    ours = tmp_path / "fanned.tif"
    completed = subprocess.run(
        [sys.executable, EXAMPLE, PROGRAM, "--map", MAP, "--grid", "40x30", "--samples", "4",
         "--tiles", "5", "--workers", "2", "-o", ours],
        capture_output=True, text=True, cwd=REPO, timeout=300,
    )
    assert completed.returncode == 0, completed.stderr
    theirs = tmp_path / "single.tif"
    run_coco("eval", PROGRAM, "--map", MAP, "--grid", "40x30", "--samples", "4", "-o", theirs)
    assert ours.read_bytes() == theirs.read_bytes()
