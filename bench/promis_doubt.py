"""ProMis's doubt step (`ConstitutionalController.apply_doubt`) on a CoCo landscape, timed for bench/doubt.sh.

Usage: promis_doubt.py LANDSCAPE.csv ERRORS.csv SAMPLES OUT.csv

- LANDSCAPE.csv: a `coco eval -o x.csv` landscape (`x,y,p`, cell centres, rows south to north).
- ERRORS.csv: `coco doubt sample` output (`errorX,errorY`) of CoCo's doubt model at one theta.

ProMis's `DoubtDensity` (an nflows masked autoregressive flow with a context) is trained on ERRORS.csv
(theta's speed and heading as a constant context, 2 layers of 32 hidden features, 20 epochs: it only has to give the landscape
errors of the right size, its training time is printed but not compared), then `apply_doubt` averages
the landscape's interpolator over SAMPLES flow samples per cell, which is what `coco eval --doubt
--doubt-method mc --doubt-samples SAMPLES` computes. Prints

    train_seconds <TAB> apply_doubt_seconds

and writes the calibrated landscape to OUT.csv (`x,y,p`, the same cells) for doubt.sh to compare.

ProMis 3.0.0 imports DC-ProbLog when the package is imported, which no PyPI ProbLog has; the doubt step
does not use it, so empty stand-ins are registered when it is missing (as in promis_testbed.py).
"""

import sys
import time

from promis_testbed import register_dcproblog_stand_ins


def main():
    if len(sys.argv) != 5:
        sys.exit("usage: promis_doubt.py LANDSCAPE.csv ERRORS.csv SAMPLES OUT.csv")
    landscape_path, errors_path, samples, out_path = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    register_dcproblog_stand_ins()
    import numpy
    import torch
    from promis import ConstitutionalController, DoubtDensity
    from promis.geo import CartesianCollection, PolarLocation

    torch.manual_seed(0)
    cells = numpy.loadtxt(landscape_path, delimiter=",", skiprows=1)
    errors = numpy.loadtxt(errors_path, delimiter=",", skiprows=1)

    # Two continuous context features (speed, heading) at theta's values: with one, ProMis pads the context
    # tensor to two columns but builds its flow for one, and the shapes do not match.
    def space(n):
        return {
            name: {"type": "continuous", "values": torch.full((n,), value, dtype=torch.float32)}
            for name, value in (("velocity", 0.5), ("heading", 0.0))
        }

    start = time.perf_counter()
    density = DoubtDensity(space(1), number_of_states=2, number_of_hidden_features=32, number_of_layers=2)
    density.fit(torch.tensor(errors, dtype=torch.float32), space(len(errors)), number_of_epochs=20, batch_size=256)
    train_seconds = time.perf_counter() - start

    landscape = CartesianCollection(PolarLocation(latitude=49.87, longitude=8.65), 1)
    landscape.append(cells[:, :2], cells[:, 2:3])
    start = time.perf_counter()
    with torch.no_grad():
        calibrated = ConstitutionalController().apply_doubt(landscape, density, space(1), samples, scaler=1.0)
    apply_seconds = time.perf_counter() - start

    values = numpy.asarray(calibrated.data["v0"], dtype=float)
    numpy.savetxt(out_path, numpy.column_stack([cells[:, :2], values]), delimiter=",", header="x,y,p", comments="", fmt="%.10f")
    print(f"{train_seconds:.6f}\t{apply_seconds:.6f}", flush=True)


if __name__ == "__main__":
    main()
