"""coco.Landscape.update against fresh landscapes of the same program and StaR Map, bit for bit."""

import numpy as np
import pytest

import coco
from conftest import TESTBED, same_bits

PROGRAM = TESTBED / "testbed.coco"
MAP = TESTBED / "testbed.geojson"
SMALL = dict(grid=(41, 29), samples=6, seed=3)


def test_a_velocity_sweep_equals_fresh_landscapes():
    program = coco.Program(PROGRAM)
    star = coco.StarMap.sample(MAP, program, **SMALL)
    landscape = coco.Landscape(program, star)
    assert same_bits(landscape.values, program.landscape(star))
    reports = []
    for mu in (0.5, 0.7, 0.95):
        reports.append(landscape.update("velocity(z)", f"normal({mu}, 0.1)"))
        fresh = program.landscape(star, set=f"velocity(z) ~ normal({mu}, 0.1).")
        assert same_bits(landscape.values, fresh)
    # The first update keeps the frontier, the next ones recompute only the velocity cone.
    assert [r["incremental"] for r in reports] == [False, True, True]
    assert all(r["recomputed_ops"] <= r["total_ops"] for r in reports)


def test_a_new_layer_and_bad_updates():
    program = coco.Program(PROGRAM)
    star = coco.StarMap.sample(MAP, program, **SMALL)
    landscape = coco.Landscape(program, star)
    mean, variance = star.layer("over", "red")
    cleared = np.zeros_like(mean)
    report = landscape.update("over(x, red)", (cleared, np.zeros_like(variance)))
    assert not report["incremental"]
    # Without red areas nothing is worse than before, and some cells are better.
    before = program.landscape(star)
    assert np.all(landscape.values >= before - 1e-15)
    assert np.any(landscape.values > before + 1e-3)
    with pytest.raises(coco.CocoError):
        landscape.update("over(x, red)", (cleared + 2.0, variance))
    with pytest.raises(coco.CocoError):
        landscape.update("over(x, blue)", (cleared, variance))
    with pytest.raises(TypeError):
        landscape.update("velocity(z)", [1, 2, 3])
