"""Bad input never crashes the interpreter: hundreds of broken programs, maps and arguments, in a child
interpreter, each must return or raise an ordinary `Exception` (a Rust panic would surface as
`pyo3_runtime.PanicException`, a `BaseException`, and a crash as a signal: both fail the test)."""

import subprocess
import sys
import textwrap

from conftest import TESTBED

CHILD = textwrap.dedent(
    """
    import random, sys, pathlib
    import coco

    testbed = pathlib.Path(sys.argv[1])
    folder = pathlib.Path(sys.argv[2])
    rng = random.Random(0)
    pieces = ["a", "X", "(", ")", ",", ".", ":-", "::", "~", "normal(", "0.5", "-", "\\\\+", "query(",
              "evidence(", "over(X, red)", "distance(X, yellow)", " > ", "constitution(X, Z)", ";",
              "'", "%", "\\n", "1e999", "nan", "[", "]", "{", "}", "|", "is", "=", "_"]
    outcomes = {"returned": 0, "raised": 0}

    def attempt(function, *args, **kwargs):
        try:
            function(*args, **kwargs)
            outcomes["returned"] += 1
        except Exception:
            outcomes["raised"] += 1

    for _ in range(300):
        text = "".join(rng.choice(pieces) for _ in range(rng.randint(0, 30)))
        attempt(coco.check, text + "\\n")
        attempt(coco.query, text + "\\n")
        attempt(coco.query, "0.5::a. query(a).", queries=text or "(")
        attempt(coco.query, "0.5::a. query(a).", evidence={text: True})
    program = coco.Program(testbed / "testbed.coco")
    maps = ['', '{', '{"type": "FeatureCollection"}', '{"type": "FeatureCollection", "features": []}',
            '{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"tag": "red"},'
            ' "geometry": {"type": "Point", "coordinates": [1e308, -1e308]}}]}', 'color,poly_oriented\\n']
    for idx, text in enumerate(maps):
        for extension in ("geojson", "csv", "star"):
            path = folder / f"map{idx}.{extension}"
            path.write_text(text)
            attempt(program.landscape, path, grid=(5, 5), samples=2)
            attempt(coco.StarMap.load, path)
            attempt(coco.StarMap.sample, path, grid=(5, 5), samples=2)
    for grid in [(0, 0), (1, 1), (2**62, 2**62), (-1, 3)]:
        attempt(program.landscape, testbed / "testbed.geojson", grid=grid, samples=1)
    for bbox in [(0, 0, 0, 0), (float("nan"),) * 4, (float("inf"), 0, 1, 1), (0, 0, 1e308, 1e308)]:
        attempt(program.landscape, testbed / "testbed.geojson", grid=(3, 3), bbox=bbox, samples=1)
    for tile in [(0, 1), (2, 1), (1, 0), (-1, 2), (1, 2**62)]:
        attempt(program.landscape, testbed / "testbed.geojson", grid=(3, 3), samples=1, tile=tile)
    attempt(program.landscape, testbed / "testbed.geojson", samples=2**62, grid=(1, 1))
    attempt(coco.write_landscape, folder / "x.npy", [[1.0]], (0, 0, 1, 1))
    attempt(coco.tile_rows, 2**63, 1, 1)
    print(outcomes)
    assert outcomes["raised"] > 100 and outcomes["returned"] > 10, outcomes
    """
)


def test_bad_input_never_crashes_the_interpreter(tmp_path):
    completed = subprocess.run(
        [sys.executable, "-c", CHILD, str(TESTBED), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert completed.returncode == 0, completed.stdout + completed.stderr
