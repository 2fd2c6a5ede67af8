"""PTX instructions per neighbour in the passes of bench variants, compiled for a GPU architecture
on any machine (Warp's NVRTC: no GPU needed). The force pass is bound by instruction issue
(bench/NOTES.md), so the count of its neighbour loop is the proxy for its time that a machine
without a GPU can measure.

    python -m bench.ptx [--variants continuity+graph,cells+continuity+graph] [--arch 90] [--out FILE.json]

For each variant its model's kernels are generated (``warpsph.engine.kernels_of``, the variant's
search), its module compiled to PTX for sm_``arch``, and for the density and force passes the
static instructions of every loop body are counted (a backward branch closes a loop). The
smallest body is the one per neighbour-list entry, or per candidate of the cell pass; a body the
compiler unrolled twice counts two entries.
"""

import argparse
import datetime
import re
import tempfile

import warp as wp

from warpsph.bench import VARIANTS
from warpsph.engine import kernels_of
from warpsph.params import resolve
from warpsph.provenance import commit
from warpsph.scenarios import get_scenario
from warpsph.studies import write_json

LABEL = re.compile(r"^(\$L__BB\d+_\d+):")
BRANCH = re.compile(r"bra(?:\.uni)?\s+(\$L__BB\d+_\d+);")


def loop_bodies(ptx: str, kernel: str) -> list:
    """Instruction counts of the loop bodies of the kernel whose entry name starts with ``kernel``
    (labels, comments and blank lines left out), in the order of their closing branches."""
    lines = ptx.split("\n")
    start = next(i for i, line in enumerate(lines) if f".entry {kernel}" in line)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith(".visible .entry")), len(lines))
    body = lines[start:end]
    labels = {m.group(1): i for i, line in enumerate(body) if (m := LABEL.match(line))}
    counts = []
    for i, line in enumerate(body):
        m = BRANCH.search(line)
        if m and labels.get(m.group(1), i) < i:
            counts.append(sum(1 for s in body[labels[m.group(1)]:i + 1]
                              if s.strip() and not s.strip().startswith(("$", "//"))))
    return counts


def variant_ptx(name: str, arch: int) -> dict:
    """{pass: loop bodies} of variant ``name`` (3D), compiled for sm_``arch``."""
    options, scenario, overrides, terms = VARIANTS[name]
    sc = get_scenario(scenario)
    size = {"n_x": 8, "n_y": 8} if scenario == "slab" else {"n_side": 8}
    setup = sc.setup(resolve(sc.params, {"dim": 3, **size, **overrides}))
    model = setup.model.replace(terms=setup.model.terms + tuple(terms))
    kernels = kernels_of(model, options.get("search", "lists"))
    with tempfile.TemporaryDirectory() as tmp:
        paths = wp.compile_aot_module(kernels.force.module, arch=arch, module_dir=tmp, use_ptx=True)
        ptx = "".join(open(p).read() for p in paths if str(p).endswith(".ptx"))
    return {k: loop_bodies(ptx, k) for k in ("number_density", "force")}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", default="continuity+graph,cells+continuity+graph")
    parser.add_argument("--arch", type=int, default=90)
    parser.add_argument("--out", default=None, help="write the counts there (JSON, with their provenance)")
    args = parser.parse_args(argv)
    wp.config.quiet = True
    table = {"benchmark": "ptx", "commit": commit(), "date": datetime.datetime.now(datetime.timezone.utc).isoformat(
        timespec="seconds"), "device": f"sm_{args.arch} (PTX from Warp's NVRTC, no GPU)", "warp": wp.__version__,
             "arch": args.arch, "variants": {}}
    for name in args.variants.split(","):
        table["variants"][name] = loops = variant_ptx(name, args.arch)
        for kernel, counts in loops.items():
            print(f"{name:<30} {kernel:<16} PTX per loop body (smallest: per entry): {counts}")
    if args.out:
        write_json(args.out, table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
