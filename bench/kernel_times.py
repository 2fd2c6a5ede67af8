"""Time per step of each kernel of a ``warpsph bench`` variant (CUDA activity records, no graph
capture), for comparing two versions kernel by kernel.

    python -m bench.kernel_times continuity+graph [--size 1e6] [--steps 20]
"""

import argparse
import inspect
import sys
from collections import defaultdict

import warp as wp


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variant")
    parser.add_argument("--size", type=float, default=1e6)
    parser.add_argument("--steps", type=int, default=20)
    args = parser.parse_args(argv)
    from warpsph import bench

    wp.config.quiet = True
    wp.config.log_level = wp.LOG_WARNING
    options, scenario, overrides, extra = bench.VARIANTS[args.variant]
    extras = "terms" if "terms" in inspect.signature(bench.time_warpsph).parameters else "changes"  # before v0.2
    run = {"n_target": int(args.size), "dim": 3, "device": wp.get_device("cuda"), "steps": 3,
           "options": {**options, "graph": False}, "scenario": scenario, "overrides": overrides, extras: extra}
    bench.time_warpsph(**run)  # compile and warm up
    wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
    bench.time_warpsph(**{**run, "steps": args.steps})
    results = wp.timing_end()
    totals, counts = defaultdict(float), defaultdict(int)
    for r in results:
        name = r.name.split("_cuda_kernel")[0]
        totals[name] += r.elapsed
        counts[name] += 1
    steps = args.steps + 3  # warm-up calls of _time included
    device = wp.get_device("cuda")
    print(f"{args.variant}, {int(args.size)} particles, {steps} steps on {device} ({device.name}), "
          "ms per step (kernel, launches)")
    for name in sorted(totals, key=totals.get, reverse=True):
        print(f"{totals[name] / steps:9.4f}  {counts[name]:5d}  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
