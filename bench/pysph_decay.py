"""Run PySPH's own Taylor-Green example and measure it as warpsph's taylor_green does (the mode
amplitude over its exact value and the L2 velocity error at each output). Runs in an environment
with PySPH, called by ``warpsph validate pysph-taylor-green``:

    python bench/pysph_decay.py SCHEME NX RE T_END OUT_DIR [EXTRA ARGUMENTS OF THE EXAMPLE ...]

prints one JSON line: times [in units of T], amplitude, l2_error, wall_s, pysph version.
"""

import glob
import json
import math
import os
import subprocess
import sys
import time

import numpy as np


def main():
    scheme, nx, re, t_end, out = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
    extra = sys.argv[6:]
    import pysph
    from pysph.solver.utils import iter_output

    T = re / (8 * math.pi ** 2)  # 1 / (2 nu k^2) with L = U = 1, k = 2 pi
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pysph.examples.taylor_green", "--scheme", scheme, "--nx", str(nx),
                    "--re", str(re), "--tf", str(t_end * T), "-d", out, "--pfreq", "200", "-q", *extra], check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    files = [f for f in glob.glob(os.path.join(out, "*.hdf5")) + glob.glob(os.path.join(out, "*.npz"))
             if os.path.basename(f).startswith("taylor_green_")]
    files.sort(key=lambda f: int(os.path.basename(f).rsplit("_", 1)[1].split(".")[0]))
    times, amplitude, l2 = [], [], []
    k = 2 * math.pi
    for solver_data, fluid in iter_output(files, "fluid"):
        t = solver_data["t"]
        x, y, u, v = fluid.x, fluid.y, fluid.u, fluid.v
        # PySPH's mode: u = -cos kx sin ky, v = sin kx cos ky
        mu, mv = -np.cos(k * x) * np.sin(k * y), np.sin(k * x) * np.cos(k * y)
        decay = math.exp(-t / T)
        amplitude.append(float(np.sum(u * mu + v * mv) / np.sum(mu * mu + mv * mv) / decay))
        l2.append(float(math.sqrt(np.sum((u - decay * mu) ** 2 + (v - decay * mv) ** 2)
                                  / np.sum((decay * mu) ** 2 + (decay * mv) ** 2))))
        times.append(t / T)
    print(json.dumps({"time": times, "amplitude": amplitude, "l2_error": l2, "wall_s": wall,
                      "pysph": pysph.__version__}))


if __name__ == "__main__":
    main()
