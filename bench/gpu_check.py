"""GPU side of the CPU/GPU agreement check: run scenarios on CUDA and keep the final states.

    python bench/gpu_check.py OUTDIR      # on a GPU machine; compare with python -m bench.compare_devices
"""

import datetime
import json
import sys

import numpy as np
import warp as wp

from warpsph.provenance import code, commit, device_name
from warpsph.run import run
from warpsph.scenarios import get_scenario

CASES = {"poiseuille": {}, "couette": {}, "poiseuille_3d": {"dim": 3, "n_across": 10, "t_out": (0.225, 1.0)}}


def main(out: str):
    wp.config.quiet = True
    wp.config.log_level = wp.LOG_WARNING
    summary = {"device": device_name("cuda"), "commit": commit(),
               "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    for label, overrides in CASES.items():
        res = run(get_scenario(label.split("_")[0]), overrides, out_dir=f"{out}/{label}", device="cuda", quiet=True)
        np.savez(f"{out}/{label}_final.npz", **res.final)
        summary[label] = {"l2_error": res.results["l2_error"].tolist(), "steps": res.steps, "wall_s": res.wall_time}
    summary["code"] = code()
    with open(f"{out}/gpu_check.json", "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main(sys.argv[1])
