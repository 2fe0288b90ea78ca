"""ProMis's StaR Map of the testbed map, timed for bench/compare.sh.

Usage: promis_testbed.py MAP.geojson SAMPLES N [N ...]

For each grid size N, builds ProMis's `StaRMap` of examples/testbed/testbed.geojson over an N x N grid
covering the map's bounding box, with the relations the testbed constitution reads (`over` red and
green, `distance` to yellow) from SAMPLES random map copies, and prints one line per grid:

    starmap_testbed_N <TAB> seconds <TAB> mean P(over red) <TAB> mean P(distance to yellow > 0.1)

The means let compare.sh check that both tools computed the same field (they agree to sampling noise),
so the ratio compares like with like.

Each feature's positional uncertainty is the map's `sigma` per tag, as a translation covariance
sigma^2 I (ProMis perturbs polygons by translation only; CoCo also rotates the yellow obstacles by
0.05 rad, so CoCo does slightly more work per sample).

ProMis 3.0.0 imports DC-ProbLog (`problog.tasks.dcproblog`) when the package is imported, for its
landscape solver. No ProbLog release on PyPI (2.1 to 2.3.0) contains DC-ProbLog; it lives on a Git
branch. The StaR Map does not use the solver, so when DC-ProbLog is missing this script registers
empty stand-ins for those modules (and says so on stderr) to import and time the StaR Map alone. The
landscape step (DC-ProbLog's sampling inference) cannot run without it and is not timed.
"""

import json
import sys
import time
import types


def register_dcproblog_stand_ins():
    """Empty stand-ins for DC-ProbLog's modules when it is not installed (see the module comment)."""
    try:
        import problog.tasks.dcproblog.parser  # noqa: F401
        import problog.tasks.dcproblog.solver  # noqa: F401
    except ImportError:
        print(
            "promis: DC-ProbLog is not installed (no PyPI release has it); "
            "timing ProMis without its solver, with empty stand-ins for its imports",
            file=sys.stderr,
        )
        for name, attributes in [
            ("problog.tasks.dcproblog", {}),
            ("problog.tasks.dcproblog.parser", {"DCParser": None}),
            ("problog.tasks.dcproblog.solver", {"InferenceSolver": None}),
        ]:
            module = types.ModuleType(name)
            module.__dict__.update(attributes)
            sys.modules[name] = module


def import_promis():
    register_dcproblog_stand_ins()
    import numpy
    import scipy.special
    from promis.geo import (
        CartesianLocation,
        CartesianMap,
        CartesianPolygon,
        CartesianRasterBand,
        PolarLocation,
    )
    from promis.star_map import StaRMap

    return numpy, scipy, CartesianLocation, CartesianMap, CartesianPolygon, CartesianRasterBand, PolarLocation, StaRMap


def main():
    if len(sys.argv) < 4:
        sys.exit("usage: promis_testbed.py MAP.geojson SAMPLES N [N ...]")
    map_path, samples, sizes = sys.argv[1], int(sys.argv[2]), [int(n) for n in sys.argv[3:]]
    numpy, scipy, CartesianLocation, CartesianMap, CartesianPolygon, CartesianRasterBand, PolarLocation, StaRMap = (
        import_promis()
    )

    with open(map_path) as handle:
        collection = json.load(handle)
    settings = collection.get("coco", {})
    tag_property = settings.get("tag_property", "tag")
    uncertainty = settings.get("uncertainty", {})

    def sigma(tag):
        return uncertainty.get(tag, uncertainty.get("*", {})).get("sigma", 0.0)

    xs, ys, polygons = [], [], []
    for feature in collection["features"]:
        geometry = feature["geometry"]
        for ring in [c for c in [geometry["coordinates"]] if geometry["type"] == "LineString"] + (
            geometry["coordinates"][:1] if geometry["type"] == "Polygon" else []
        ):
            xs += [p[0] for p in ring]
            ys += [p[1] for p in ring]
        tag = feature["properties"].get(tag_property)
        if geometry["type"] != "Polygon" or tag not in ("red", "green", "yellow"):
            continue
        outer = geometry["coordinates"][0][:-1]
        s = sigma(tag)
        polygons.append(
            (tag, [CartesianLocation(east=x, north=y) for x, y in outer], s * s * numpy.eye(2))
        )
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)

    for n in sizes:
        start = time.perf_counter()
        origin = PolarLocation(latitude=49.87, longitude=8.65)
        features = [
            CartesianPolygon(locations, location_type=tag, covariance=covariance, origin=origin)
            for tag, locations, covariance in polygons
        ]
        # The map's frame is centred on the origin: shift the features so that the grid's centre is it.
        centre_x, centre_y = (x0 + x1) / 2, (y0 + y1) / 2
        features = [
            CartesianPolygon(
                [CartesianLocation(east=l.east - centre_x, north=l.north - centre_y) for l in f.locations],
                location_type=f.location_type,
                covariance=f.covariance,
                origin=origin,
            )
            for f in features
        ]
        uam = CartesianMap(origin, features)
        # ProMis's raster puts its first and last points on the band's edges (linspace), CoCo evaluates
        # cell centres: a band narrower by one cell puts ProMis's points on CoCo's cell centres.
        grid = CartesianRasterBand(origin, (n, n), (x1 - x0) * (n - 1) / n, (y1 - y0) * (n - 1) / n)
        star_map = StaRMap(uam)
        star_map.sample(grid, samples, {"over": ["red", "green"], "distance": ["yellow"]})
        seconds = time.perf_counter() - start
        over_red = numpy.mean(star_map.relations["over"]["red"].parameters.values()[:, 0])
        # ProMis keeps the distance's mean and variance over the samples: the testbed's rule_2 reads it as
        # a normal random variable, so P(distance > 0.1) per cell is the normal tail (a step where the
        # variance is 0).
        moments = star_map.relations["distance"]["yellow"].parameters.values()
        mean, deviation = moments[:, 0], numpy.sqrt(moments[:, 1])
        with numpy.errstate(divide="ignore", invalid="ignore"):
            tail = 0.5 * scipy.special.erfc((0.1 - mean) / (deviation * numpy.sqrt(2.0)))
        far = numpy.mean(numpy.where(deviation > 0, tail, (mean > 0.1).astype(float)))
        print(f"starmap_testbed_{n}\t{seconds:.6f}\t{over_red:.6f}\t{far:.6f}", flush=True)


if __name__ == "__main__":
    main()
