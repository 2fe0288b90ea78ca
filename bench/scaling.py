"""Landscape throughput per core, for docs/scaling.md: how many cells per second one core evaluates, on
the testbed and on a synthetic city block at 1 m, and what a whole city at 1 m would need.

Each measurement runs in a child interpreter with RAYON_NUM_THREADS set (rayon reads it once, when its
pool starts), evaluates one row band of the grid through the `coco` package (`tile=(1, n)`: exactly the
work of one Dask task), and prints the StaR Map and circuit shares. Run it against a release build:

    pip install ./python && python bench/scaling.py          # COCO_CITY_SIDE=3000 for a 3 km city
"""

import json
import os
import pathlib
import random
import subprocess
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parents[1]

CITY_PROGRAM = """\
% A synthetic city: buildings to avoid, roads to keep 5 m from, parks with a speed limit.
velocity(z) ~ normal(8.0, 1.0).
clear_of_buildings(X) :- \\+ over(X, building).
clear_of_roads(X) :- distance(X, road) > 5.
park_rule(X, Z) :- \\+ over(X, park); velocity(Z) < 6.
constitution(X, Z) :- clear_of_buildings(X), clear_of_roads(X), park_rule(X, Z).
"""

CHILD = """
import sys, time, coco
program_path, map_path, n_x, n_y, tiles, samples = sys.argv[1:7]
n_x, n_y, tiles, samples = int(n_x), int(n_y), int(tiles), int(samples)
program = coco.Program(program_path)
start = time.perf_counter()
band = program.landscape(map_path, grid=(n_x, n_y), samples=samples, tile=(1, tiles), force=True)
seconds = time.perf_counter() - start
print(band.size, seconds)
"""


def city_map(side_m, seed=0):
    """A square city of `side_m` metres: blocks of buildings between a street grid, a park per 9 blocks."""
    rng = random.Random(seed)
    features = []
    block = 100.0
    for bx in range(int(side_m // block)):
        for by in range(int(side_m // block)):
            x0, y0 = bx * block, by * block
            if (bx % 3, by % 3) == (1, 1):
                features.append(polygon("park", x0 + 10, y0 + 10, x0 + 90, y0 + 90))
                continue
            for _ in range(6):
                w, h = rng.uniform(10, 30), rng.uniform(10, 30)
                x, y = rng.uniform(x0 + 10, x0 + 90 - w), rng.uniform(y0 + 10, y0 + 90 - h)
                features.append(polygon("building", x, y, x + w, y + h))
    for k in range(int(side_m // block) + 1):
        features.append(line("road", [k * block, 0], [k * block, side_m]))
        features.append(line("road", [0, k * block], [side_m, k * block]))
    return {
        "type": "FeatureCollection",
        "coco": {"frame": "metric", "uncertainty": {"*": {"sigma": 1.0}}},
        "features": features,
    }


def polygon(tag, x0, y0, x1, y1):
    ring = [[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]
    return {"type": "Feature", "properties": {"tag": tag}, "geometry": {"type": "Polygon", "coordinates": [ring]}}


def line(tag, a, b):
    return {"type": "Feature", "properties": {"tag": tag}, "geometry": {"type": "LineString", "coordinates": [a, b]}}


def measure(program, map_path, n_x, n_y, tiles, samples, threads):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(program), str(map_path), str(n_x), str(n_y), str(tiles), str(samples)],
        capture_output=True, text=True, env=env, check=True,
    ).stdout.split()
    cells, seconds = int(out[0]), float(out[1])
    return cells, seconds


def main():
    folder = pathlib.Path(tempfile.mkdtemp(prefix="coco-scaling-"))
    side = int(os.environ.get("COCO_CITY_SIDE", "1000"))  # metres; the grid is side x side cells
    tiles = int(os.environ.get("COCO_CITY_TILES", "4"))  # the measured band is one of this many
    (folder / "city.geojson").write_text(json.dumps(city_map(side)))
    (folder / "city.coco").write_text(CITY_PROGRAM)
    cases = [
        ("testbed 1000x1000, 25 samples", REPO / "examples/testbed/testbed.coco",
         REPO / "examples/testbed/testbed.geojson", 1000, 1000, 4, 25),
        (f"city {side} m x {side} m at 1 m, 25 samples", folder / "city.coco",
         folder / "city.geojson", side, side, tiles, 25),
    ]
    n_cores = os.cpu_count() or 1
    for name, program, map_path, n_x, n_y, tiles, samples in cases:
        for threads in sorted({1, n_cores}):
            # A one-row band costs what every task pays once (loading the map, drawing the copies,
            # compiling); the difference to a large band is the per-cell rate.
            one_cells, one_seconds = measure(program, map_path, n_x, n_y, n_y, samples, threads)
            cells, seconds = measure(program, map_path, n_x, n_y, tiles, samples, threads)
            rate = (cells - one_cells) / max(seconds - one_seconds, 1e-9)
            print(f"{name}: band of {cells} cells on {threads} thread(s): {seconds:.3f} s "
                  f"(one row: {one_seconds:.3f} s); {rate:,.0f} cells/s, "
                  f"{rate / threads:,.0f} cells/s per core")
    features = len(city_map(side)["features"])
    print(f"(city map: {features} features, {features / (side / 1000) ** 2:.0f} per km^2)")


if __name__ == "__main__":
    main()
