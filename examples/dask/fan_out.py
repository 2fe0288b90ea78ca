"""Fan a compliance landscape out over a Dask cluster in row tiles, and stitch the tiles into one GeoTIFF.

Each task evaluates one row band of the grid with the `coco` Python package
(`Program.landscape(..., tile=(i, n))`): it samples the StaR Map for its rows only and evaluates the
circuit there, so the work of a landscape splits evenly over the workers, and the bands stacked
(`numpy.vstack`, row 0 south) equal the single-process landscape bit for bit (every sampled copy of
the map depends on the seed and the copy index alone). The program is sent as text and compiled once per
worker process; the map is read by the workers from its path, so on a real cluster it must be on a
shared file system (or copied beside every worker).

Run it on a LocalCluster of 2 worker processes:

    python examples/dask/fan_out.py examples/testbed/testbed.coco --map examples/testbed/testbed.geojson \\
        --grid 600x600 --tiles 8 -o testbed.tif

or on any running cluster by giving its scheduler: `--address tcp://scheduler:8786`.
"""

import argparse
import functools
import pathlib
import sys
import time

import numpy as np

import coco


@functools.lru_cache(maxsize=4)
def _program(text, name):
    """The program compiled once per worker process (a coco.Program is not sent over the wire)."""
    del name  # part of the cache key only, so two programs of the same text share one compilation
    return coco.Program(text)


def evaluate_tile(program_text, map_path, tile, tiles, options):
    """One row band: `(tile, array of shape (rows, n_x))`. Runs on a worker."""
    program = _program(program_text, options.get("name", ""))
    band = program.landscape(map_path, tile=(tile, tiles), **options.get("landscape", {}))
    return tile, band


def fan_out(client, program_path, map_path, tiles, **landscape_options):
    """The landscape of `program_path` over `map_path`, evaluated as `tiles` row bands on `client`'s
    workers and stacked; `landscape_options` are those of `coco.Program.landscape`."""
    program_text = pathlib.Path(program_path).read_text(encoding="utf-8")
    options = {"name": str(program_path), "landscape": landscape_options}
    map_path = str(pathlib.Path(map_path).resolve())
    futures = [
        client.submit(evaluate_tile, program_text, map_path, tile, tiles, options, pure=False)
        for tile in range(1, tiles + 1)
    ]
    bands = dict(client.gather(futures))
    return np.vstack([bands[tile] for tile in range(1, tiles + 1)])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("program", type=pathlib.Path)
    parser.add_argument("--map", required=True, type=pathlib.Path)
    parser.add_argument("--grid", default="300x300", help="columns x rows, as for coco eval")
    parser.add_argument("--bbox", help="x_min,y_min,x_max,y_max in metres (default: the map's)")
    parser.add_argument("--samples", type=int, default=25)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", action="append", default=[], help="a clause replacing the file's clauses")
    parser.add_argument("--tiles", type=int, default=8)
    parser.add_argument("--address", help="a Dask scheduler; default: a LocalCluster")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    parser.add_argument("-o", "--output", required=True, type=pathlib.Path, help=".tif, .npy, .csv or .png")
    args = parser.parse_args(argv)

    from dask.distributed import Client, LocalCluster

    n_x, n_y = (int(part) for part in args.grid.lower().split("x"))
    bbox = tuple(float(part) for part in args.bbox.split(",")) if args.bbox else None
    landscape_options = dict(grid=(n_x, n_y), bbox=bbox, samples=args.samples, seed=args.seed)
    if args.set:
        landscape_options["set"] = args.set
    if args.address:
        client, cluster = Client(args.address), None
    else:
        cluster = LocalCluster(
            n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    try:
        start = time.perf_counter()
        landscape = fan_out(client, args.program, args.map, args.tiles, **landscape_options)
        seconds = time.perf_counter() - start
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    program = coco.Program(args.program)
    coco.write_landscape(
        args.output,
        landscape,
        bbox or coco.map_bbox(args.map),
        title=args.program.name,
        query=f"P({program.query})",
    )
    print(
        f"wrote {args.output}: P({program.query}) over {n_x}x{n_y} cells in {args.tiles} tiles, "
        f"{seconds:.2f} s ({n_x * n_y / seconds:,.0f} cells/s)",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
