"""A/B timing of this tree against an earlier one on the same device: ``warpsph bench`` of each, in
alternating processes, each process timing Warp's own example beside its variants.

    python -m bench.ab --baseline DIR --baseline-commit 39c024c --variants continuity+graph,reorder+graph \\
        [--size 1e6] [--repeats 3] [--device cuda] [--out results.json]

``DIR`` holds the earlier warpsph installed with ``pip install --no-deps --target DIR``; this tree
is the warpsph that ``python -P -m warpsph.cli`` imports here. Rows are the median over the
repeats of ns per particle-step and of the speed-up over Warp's example (measured in the same
process, so it does not depend on the device's clock of the moment); the JSON keeps every run,
the device's name, both commits, the date and the code record of this tree's process
(``warpsph.provenance.code``).
"""

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
import tempfile

from warpsph.provenance import commit

COLUMNS = ("particles", "neighbours", "ms_per_step", "ns_per_particle_step", "interactions_per_s",
           "builds_per_100_steps", "ms_per_build", "launches", "bytes_per_particle", "speedup")


def bench(path: str | None, args) -> tuple:
    """(device line, {variant: row}, code record) of one ``warpsph bench`` process with ``path``
    first on PYTHONPATH (None: this environment's warpsph, whose JSON gives the record of the
    modules it imported; an earlier tree's: None)."""
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = os.pathsep.join([os.path.abspath(path)] + env.get("PYTHONPATH", "").split(os.pathsep))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "bench.json")
        cmd = [sys.executable, "-P", "-m", "warpsph.cli", "bench", "--device", args.device, "--dim", "3", "--sizes",
               args.size, "--steps", str(args.steps), "--variants", args.variants]
        if path is None:
            cmd += ["--out", out]
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd="/tmp")
        if proc.returncode != 0:
            raise RuntimeError(proc.stdout + proc.stderr)
        record = None
        if path is None:
            with open(out) as f:
                record = json.load(f)["code"]
    rows, device = {}, ""
    for line in proc.stdout.splitlines():
        if line.startswith("device "):
            device = line
        tokens = line.split()
        if len(tokens) < 11:
            continue
        try:
            values = [float(t) for t in tokens[-10:]]
        except ValueError:
            continue
        rows[" ".join(tokens[:-10])] = dict(zip(COLUMNS, values))
    return device, rows, record


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, help="folder of the earlier warpsph (pip --target)")
    parser.add_argument("--baseline-commit", required=True)
    parser.add_argument("--variants", required=True)
    parser.add_argument("--size", default="1e6", help="particles of the box: one size (rows are keyed by variant)")
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--device", default="cuda")
    parser.add_argument("--out", default="ab.json")
    args = parser.parse_args(argv)
    try:
        float(args.size)
    except ValueError:
        parser.error(f"--size {args.size!r}: one number of particles, e.g. 1e6 (an A/B times one size)")
    runs = {"this": [], "baseline": []}
    device, record = "", None
    for k in range(args.repeats):
        for label, path in (("this", None), ("baseline", args.baseline)):
            device, rows, code = bench(path, args)
            record = code or record
            runs[label].append(rows)
            print(f"repeat {k + 1} {label}: " + ", ".join(f"{v} {r['ns_per_particle_step']:.3f} ns ({r['speedup']:.2f}x)"
                                                          for v, r in rows.items() if v != "warp example"), flush=True)
    table = {"device": device, "this": commit(), "baseline": args.baseline_commit,
             "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
             "size": args.size, "steps": args.steps, "repeats": args.repeats, "code": record, "runs": runs,
             "median": {}}
    print(device)
    print(f"{'variant':<26} {'this ns':>9} {'base ns':>9} {'this/base':>9} {'this x':>7} {'base x':>7}")
    for variant in runs["this"][0]:
        med = {label: {c: statistics.median(r[variant][c] for r in runs[label]) for c in ("ns_per_particle_step", "speedup")}
               for label in runs}
        table["median"][variant] = med
        ratio = med["this"]["ns_per_particle_step"] / med["baseline"]["ns_per_particle_step"]
        print(f"{variant:<26} {med['this']['ns_per_particle_step']:>9.3f} {med['baseline']['ns_per_particle_step']:>9.3f} "
              f"{ratio:>9.3f} {med['this']['speedup']:>7.2f} {med['baseline']['speedup']:>7.2f}")
    with open(args.out + ".part", "w") as f:
        json.dump(table, f, indent=1)
    os.replace(args.out + ".part", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
