"""CoCo from Python: check constitutions, answer queries exactly, evaluate compliance landscapes.

A *constitution* is a probabilistic logic program (ProbLog-compatible, plus distributional clauses) that
says when an agent complies with the rules of the space it moves in. This package runs CoCo's own
driver, the one behind the ``coco`` command, so every number equals the CLI's:

>>> import coco
>>> program = coco.Program("examples/testbed/testbed.coco")
>>> landscape = program.landscape("examples/testbed/testbed.geojson")   # numpy, shape (300, 300)
>>> coco.query("examples/problog/alarm.pl")["burglary"]
0.981939264784...

- ``check(program)`` lists every diagnostic; ``query(program, queries, evidence)`` answers at a point;
- ``Program(program)`` compiles once; ``.landscape(map, grid, bbox, samples, seed, set, evidence)``
  gives ``P(query | x)`` over a grid, row 0 in the south (``numpy.flipud`` for a north-up image);
- ``StarMap.sample/load/save`` keep a sampled map for repeated evaluations;
- ``Landscape(program, star_map)`` keeps a landscape whose ``update(input, values)`` re-evaluates only
  what depends on the changed perception value or map layer;
- ``tile_rows`` and ``landscape(..., tile=(i, n))`` cut a grid into row bands that equal the whole
  landscape bit for bit when stacked (``numpy.vstack``), for Dask or any other fan-out;
  ``write_landscape`` writes an array as .npy, GeoTIFF, .csv or .png.

Errors in a program raise ``CocoError``, whose ``diagnostics`` list every problem. Evaluation releases
the GIL.
"""

from ._native import (
    DEFAULT_MIN_SIGMA,
    MAX_CELLS,
    CocoError,
    Diagnostic,
    Landscape,
    Program,
    StarMap,
    check,
    map_bbox,
    query,
    tile_rows,
    write_landscape,
)

__all__ = [
    "DEFAULT_MIN_SIGMA",
    "MAX_CELLS",
    "CocoError",
    "Diagnostic",
    "Program",
    "Landscape",
    "StarMap",
    "check",
    "map_bbox",
    "query",
    "tile_rows",
    "write_landscape",
]
