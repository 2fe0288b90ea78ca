"""Resin (pyresin) on the testbed constitution, over the same StaR Map columns as CoCo's bench.

Usage: resin_testbed.py DIR, where DIR holds the little-endian f64 columns that
`cargo bench -p coco-eval --bench compare` writes when COCO_COMPARE_EXPORT=DIR is set: over_red.f64,
over_green.f64, distance_yellow_mean.f64, distance_yellow_sigma.f64 (300 x 300 cells, grid order).
Prints tab-separated `measure  seconds` lines (medians): `full_update` over 90,000 cells and over
1,440,000 (the columns tiled 4 x 4, as CoCo's bench does), the discrete variant, and the reactive
`update()` after a new velocity distribution is written (Resin's re-evaluation of what changed).
The program is the testbed's, in Resin's syntax; the writes happen before the clock starts.
"""

import sys
import time

import numpy as np
from resin import Resin

PROGRAM = """
red <- source("/map/red", Probability).
green <- source("/map/green", Probability).
distance <- source("/map/distance", Density).
speed <- source("/sensors/speed", Density).
rule_1 if not red.
rule_2 if distance > 0.1.
rule_3 if not green.
rule_3 if speed < 0.8.
constitution if rule_1 and rule_2 and rule_3.
constitution -> target("/constitution").
"""

DISCRETE = """
red <- source("/map/red", Probability).
green <- source("/map/green", Probability).
yellow <- source("/map/yellow", Probability).
speed <- source("/sensors/speed", Density).
rule_1 if not red.
rule_2 if not yellow.
rule_3 if not green.
rule_3 if speed < 0.8.
constitution if rule_1 and rule_2 and rule_3.
constitution -> target("/constitution").
"""


def median(runs, f):
    f()
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    times.sort()
    return times[len(times) // 2]


def tiled(column, n, k):
    grid = column.reshape(n, n)
    return np.tile(grid, (k, k)).reshape(-1)


def load(directory, name):
    return np.fromfile(f"{directory}/{name}.f64", dtype="<f8")


def main():
    directory = sys.argv[1]
    red = load(directory, "over_red")
    green = load(directory, "over_green")
    mean = load(directory, "distance_yellow_mean")
    sigma = load(directory, "distance_yellow_sigma")
    n = int(round(len(red) ** 0.5))
    for label, k, runs in (("circuit_90k", 1, 21), ("circuit_1440k", 4, 7)):
        cells = len(red) * k * k
        resin = Resin.compile(PROGRAM, value_size=cells)
        resin.make_writer("/map/red").write(tiled(red, n, k).tolist())
        resin.make_writer("/map/green").write(tiled(green, n, k).tolist())
        resin.make_writer("/map/distance").write(
            "normal", [tiled(mean, n, k).tolist(), tiled(sigma, n, k).tolist()]
        )
        speed = resin.make_writer("/sensors/speed")
        speed.write("normal", [[0.3] * cells, [0.1] * cells])
        circuit = resin.get_reactive_circuit()
        seconds = median(runs, circuit.full_update)
        print(f"{label}\t{seconds:.6f}", flush=True)
        if k == 1:
            # Reactive update: a new velocity distribution, then recompute only what depends on it.
            times = []
            for step in range(runs):
                speed.write("normal", [[0.2 + 0.02 * step] * cells, [0.1] * cells])
                start = time.perf_counter()
                circuit.update()
                times.append(time.perf_counter() - start)
            times.sort()
            print(f"update_velocity_90k\t{times[len(times) // 2]:.6f}", flush=True)
        else:
            resin = Resin.compile(DISCRETE, value_size=cells)
            resin.make_writer("/map/red").write(tiled(red, n, k).tolist())
            resin.make_writer("/map/green").write(tiled(green, n, k).tolist())
            resin.make_writer("/map/yellow").write(tiled(green, n, k).tolist())
            resin.make_writer("/sensors/speed").write("normal", [[0.3] * cells, [0.1] * cells])
            circuit = resin.get_reactive_circuit()
            print(f"discrete_1440k\t{median(runs, circuit.full_update):.6f}", flush=True)


if __name__ == "__main__":
    main()
