"""CPU side of the CPU/GPU agreement check: rerun bench/gpu_check.py's cases on the CPU and
compare the final states particle by particle (both stored in id order).

    python -m bench.compare_devices GPU_OUTDIR     # from the repository root
"""

import sys
import tempfile

import numpy as np

from bench.gpu_check import CASES  # noqa: E402  (run from the repository root)
from warpsph.run import run
from warpsph.scenarios import get_scenario


def main(gpu_dir: str):
    for label, overrides in CASES.items():
        with tempfile.TemporaryDirectory() as out:
            cpu = run(get_scenario(label.split("_")[0]), overrides, out_dir=out, device="cpu", quiet=True,
                      log=lambda *_: None)
        gpu = np.load(f"{gpu_dir}/{label}_final.npz")
        assert np.array_equal(cpu.final["pid"], gpu["pid"])
        v_scale = np.abs(cpu.final["v"]).max()
        dv = np.abs(cpu.final["v"] - gpu["v"]).max() / v_scale
        dx = np.abs(cpu.final["x"] - gpu["x"]).max()
        print(f"{label}: max |v_cpu - v_gpu| / max |v| = {dv:.2e}; max |x_cpu - x_gpu| = {dx:.2e} m; "
              f"L2 error cpu {cpu.results['l2_error'][-1]:.6e}")


if __name__ == "__main__":
    main(sys.argv[1])
