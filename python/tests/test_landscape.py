"""Program.landscape, StarMap and tiles against `coco eval`'s .npy, bit for bit, on the examples."""

import threading

import numpy as np
import pytest

import coco
from conftest import EXAMPLES, TESTBED, same_bits

PROGRAM = TESTBED / "testbed.coco"
MAP = TESTBED / "testbed.geojson"
SMALL = dict(grid=(41, 29), samples=6, seed=3)
SMALL_FLAGS = ["--grid", "41x29", "--samples", "6", "--seed", "3"]


def test_testbed_equals_coco_eval(cli_landscape):
    ours = coco.Program(PROGRAM).landscape(MAP, **SMALL)
    theirs = cli_landscape(PROGRAM, MAP, *SMALL_FLAGS)
    assert ours.shape == (29, 41) and ours.dtype == np.float64
    assert same_bits(ours, theirs)
    # Not a constant field: the obstacles and the red areas are there.
    assert ours.min() < 0.5 < ours.max()


def test_set_evidence_and_query_equal_the_cli(cli_landscape):
    program = coco.Program(PROGRAM)
    fast = "velocity(z) ~ normal(0.9, 0.1)."
    ours = program.landscape(MAP, set=fast, **SMALL)
    assert same_bits(ours, cli_landscape(PROGRAM, MAP, "--set", fast, *SMALL_FLAGS))
    assert not same_bits(ours, program.landscape(MAP, **SMALL))
    ours = program.landscape(MAP, evidence={"rule_1(x)": True}, **SMALL)
    theirs = cli_landscape(PROGRAM, MAP, "--evidence", "rule_1(x)=true", *SMALL_FLAGS)
    assert same_bits(ours, theirs)
    ours = program.landscape(MAP, query="rule_2(X)", **SMALL)
    assert same_bits(ours, cli_landscape(PROGRAM, MAP, "--query", "rule_2(X)", *SMALL_FLAGS))


def test_default_grid_and_the_urban_example(cli_landscape):
    urban = EXAMPLES / "urban"
    ours = coco.Program(urban / "urban.coco").landscape(urban / "urban.geojson", samples=2)
    assert ours.shape == (300, 300)
    assert same_bits(ours, cli_landscape(urban / "urban.coco", urban / "urban.geojson", "--samples", "2"))


def test_bbox_and_sigma_equal_the_cli(cli_landscape):
    program = coco.Program(PROGRAM)
    ours = program.landscape(MAP, bbox=(-1.0, -0.5, 2.0, 1.5), sigma={"yellow": 0.2}, **SMALL)
    theirs = cli_landscape(
        PROGRAM, MAP, "--bbox", "-1,-0.5,2,1.5", "--sigma", "yellow=0.2", *SMALL_FLAGS
    )
    assert same_bits(ours, theirs)


def test_tiles_stacked_equal_the_whole():
    program = coco.Program(PROGRAM)
    whole = program.landscape(MAP, **SMALL)
    for tiles in (1, 2, 5, 29):
        bands = [program.landscape(MAP, tile=(i, tiles), **SMALL) for i in range(1, tiles + 1)]
        for i, band in enumerate(bands, start=1):
            start, end = coco.tile_rows(29, i, tiles)
            assert band.shape == (end - start, 41)
        assert same_bits(np.vstack(bands), whole), tiles
    with pytest.raises(ValueError):
        program.landscape(MAP, tile=(3, 2), **SMALL)
    with pytest.raises(ValueError):
        program.landscape(MAP, tile=(1, 30), **SMALL)
    with pytest.raises(ValueError):
        coco.tile_rows(0, 1, 1)


def test_star_map_sample_save_load(tmp_path, cli_landscape, run_coco):
    program = coco.Program(PROGRAM)
    star = coco.StarMap.sample(MAP, program, **SMALL)
    assert star.grid == (41, 29) and star.samples == 6 and star.seed == 3
    assert star.relations == program.relations
    whole = program.landscape(MAP, **SMALL)
    assert same_bits(program.landscape(star), whole)
    path = tmp_path / "testbed.star"
    star.save(path)
    loaded = coco.StarMap.load(path)
    assert same_bits(program.landscape(loaded), whole)
    assert same_bits(program.landscape(path), whole)
    assert same_bits(program.landscape(path, tile=(2, 3)), whole[slice(*coco.tile_rows(29, 2, 3))])
    # The CLI reads the saved file and gives the same landscape.
    assert same_bits(cli_landscape(PROGRAM, path), whole)
    # A StaR Map made by `coco starmap` loads too, with all relations of the map.
    cli_star = tmp_path / "cli.star"
    run_coco("starmap", MAP, "--grid", "41x29", "--samples", "6", "--seed", "3", "-o", cli_star)
    everything = coco.StarMap.load(cli_star)
    assert set(program.relations) <= set(everything.relations)
    assert same_bits(program.landscape(everything), whole)
    mean, variance = star.layer("over", "red")
    assert mean.shape == variance.shape == (29, 41)
    assert 0 < mean.max() <= 1 and variance.min() >= 0
    with pytest.raises(KeyError):
        star.layer("over", "purple")
    with pytest.raises(KeyError):
        star.layer("under", "red")
    with pytest.raises(ValueError):
        program.landscape(star, grid=(10, 10))


def test_write_landscape_equals_the_cli_files(tmp_path, run_coco):
    whole = coco.Program(PROGRAM).landscape(MAP, **SMALL)
    bbox = coco.StarMap.sample(MAP, None, **SMALL).bbox
    for extension in ("npy", "tif"):
        ours = tmp_path / f"ours.{extension}"
        theirs = tmp_path / f"theirs.{extension}"
        coco.write_landscape(ours, whole, bbox, title="testbed.coco")
        run_coco("eval", PROGRAM, "--map", MAP, *SMALL_FLAGS, "-o", theirs)
        assert ours.read_bytes() == theirs.read_bytes(), extension
    with pytest.raises(ValueError):
        coco.write_landscape(tmp_path / "x.bmp", whole, bbox)
    with pytest.raises(ValueError):
        coco.write_landscape(tmp_path / "missing" / "x.npy", whole, bbox)
    assert coco.map_bbox(MAP) == bbox


def test_threads_evaluate_in_parallel_and_agree():
    program = coco.Program(PROGRAM)
    results = [None] * 4

    def work(slot):
        results[slot] = program.landscape(MAP, **SMALL)

    threads = [threading.Thread(target=work, args=(slot,)) for slot in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert all(same_bits(result, results[0]) for result in results)


def test_bad_landscape_input_raises(tmp_path):
    program = coco.Program(PROGRAM)
    with pytest.raises(FileNotFoundError):
        program.landscape(tmp_path / "missing.geojson")
    broken = tmp_path / "broken.geojson"
    broken.write_text('{"type": "FeatureCollection", "features": [')
    with pytest.raises(coco.CocoError):
        program.landscape(broken)
    with pytest.raises(ValueError):
        program.landscape(MAP, grid=(0, 10))
    with pytest.raises(ValueError):
        program.landscape(MAP, grid=(10_000, 10_000))
    with pytest.raises(ValueError):
        program.landscape(MAP, samples=0)
    with pytest.raises(ValueError):
        program.landscape(MAP, bbox=(1.0, 1.0, 0.0, 0.0))
    with pytest.raises(ValueError):
        program.landscape(MAP, min_sigma=-1.0)
    with pytest.raises(TypeError):
        program.landscape(42)
    with pytest.raises(coco.CocoError) as raised:
        program.landscape(MAP, set="velocity(z) ~ normal(0.5, ).", **SMALL)
    assert raised.value.diagnostics[0].file == "--set"
    with pytest.raises(coco.CocoError) as raised:
        coco.Program("a. query(a).")
    assert raised.value.diagnostics
    with pytest.raises(coco.CocoError):
        coco.StarMap.load(broken)
    with pytest.warns(UserWarning, match="purple"):
        coco.Program("constitution(X, z) :- \\+ over(X, purple).").landscape(MAP, **SMALL)
