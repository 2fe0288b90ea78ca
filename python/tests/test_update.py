"""coco.Landscape.update against fresh landscapes of the same program and StaR Map, bit for bit."""

import json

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


def moved_red(tmp_path, dx):
    """The testbed map with its first red polygon moved by dx metres east."""
    collection = json.loads(MAP.read_text())
    red = next(f for f in collection["features"] if f["properties"].get("color") == "red")
    red["geometry"]["coordinates"] = [[[x + dx, y] for x, y in ring] for ring in red["geometry"]["coordinates"]]
    path = tmp_path / f"moved_{dx}.geojson"
    path.write_text(json.dumps(collection))
    return path


def test_resample_only_what_changed_equals_a_fresh_sample(tmp_path):
    program = coco.Program(PROGRAM)
    star = coco.StarMap.sample(MAP, program, **SMALL)
    moved = moved_red(tmp_path, 0.3)
    resampled = star.resample(moved)
    assert resampled.resampled_tags == ["red"]
    fresh = coco.StarMap.sample(moved, program, **SMALL)
    for relation in resampled.relations:
        name, tag = relation.split("(X, ")
        for ours, theirs in zip(resampled.layer(name, tag[:-1]), fresh.layer(name, tag[:-1])):
            assert same_bits(ours, theirs)
    # The red layer changed, the others are the old map's.
    assert not same_bits(resampled.layer("over", "red")[0], star.layer("over", "red")[0])
    assert same_bits(resampled.layer("over", "green")[0], star.layer("over", "green")[0])
    # A new uncertainty for one tag re-samples that tag; nothing changed, nothing re-sampled.
    wider = star.resample(sigma={"green": 0.2})
    assert wider.resampled_tags == ["green"]
    assert same_bits(
        wider.layer("over", "green")[0], coco.StarMap.sample(MAP, program, sigma={"green": 0.2}, **SMALL).layer("over", "green")[0]
    )
    assert star.resample().resampled_tags == []
    # A loaded StaR Map cannot be re-sampled this way.
    path = tmp_path / "testbed.star"
    star.save(path)
    with pytest.raises(ValueError, match="does not hold its map"):
        coco.StarMap.load(path).resample(moved)
