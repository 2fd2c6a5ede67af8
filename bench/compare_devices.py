"""CPU side of the CPU/GPU agreement check: rerun bench/gpu_check.py's cases on the CPU and
compare the final states particle by particle (both stored in id order); writes
``bench/results/cpu_gpu_agreement_<gpu>_<commit>.json``.

    python -m bench.compare_devices GPU_OUTDIR     # from the repository root
"""

import datetime
import json
import os
import sys
import tempfile

import numpy as np
import warp as wp

from bench.gpu_check import CASES  # noqa: E402  (run from the repository root)
from warpsph.provenance import code, commit, device_name
from warpsph.run import run
from warpsph.scenarios import get_scenario


def main(gpu_dir: str, out: str = "bench/results"):
    wp.config.quiet = True
    wp.config.log_level = wp.LOG_WARNING
    with open(f"{gpu_dir}/gpu_check.json") as f:
        gpu_run = json.load(f)
    table = {"gpu": gpu_run["device"], "gpu_commit": gpu_run.get("commit", "unknown"), "gpu_date": gpu_run.get("date"),
             "cpu": device_name("cpu"), "cpu_commit": commit(),
             "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"), "cases": {}}
    for label, overrides in CASES.items():
        with tempfile.TemporaryDirectory() as tmp:
            cpu = run(get_scenario(label.split("_")[0]), overrides, out_dir=tmp, device="cpu", quiet=True,
                      log=lambda *_: None)
        gpu = np.load(f"{gpu_dir}/{label}_final.npz")
        assert np.array_equal(cpu.final["pid"], gpu["pid"])
        dv = float(np.abs(cpu.final["v"] - gpu["v"]).max() / np.abs(cpu.final["v"]).max())
        dx = float(np.abs(cpu.final["x"] - gpu["x"]).max())
        table["cases"][label] = {"parameters": overrides, "steps": cpu.steps, "max_dv_over_max_v": dv, "max_dx": dx,
                                 "l2_error_cpu": cpu.results["l2_error"].tolist(),
                                 "l2_error_gpu": gpu_run[label]["l2_error"]}
        print(f"{label}: max |v_cpu - v_gpu| / max |v| = {dv:.2e}; max |x_cpu - x_gpu| = {dx:.2e} m; "
              f"L2 error cpu {cpu.results['l2_error'][-1]:.6e}, gpu {gpu_run[label]['l2_error'][-1]:.6e}")
    table.update(code=code(), gpu_code=gpu_run.get("code"))  # the modules of each side's process
    gpu_name = gpu_run["device"].split()[1].lower() if len(gpu_run["device"].split()) > 1 else "gpu"
    path = os.path.join(out, f"cpu_gpu_agreement_{gpu_name}_{table['gpu_commit'].replace('+', '_')}.json")
    with open(path + ".part", "w") as f:
        json.dump(table, f, indent=1)
    os.replace(path + ".part", path)
    print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv[1])
