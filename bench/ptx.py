"""Instructions per neighbour in the passes of bench variants, compiled for a GPU architecture on
any machine (Warp's NVRTC: no GPU needed). The force pass is bound by instruction issue and the
L1 cache (bench/NOTES.md), so the count of its neighbour loop is the proxy for its time that a
machine without a GPU can measure, blind to how many cache sectors its loads touch (192cebc).

    python -m bench.ptx [--variants continuity+graph,cells+continuity+graph] [--arch 90] [--sass] [--out FILE.json]

For each variant its model's kernels are generated (``warpsph.engine.kernels_of``, the variant's
search), its module compiled for sm_``arch``, and for the density and force passes the static
instructions of every loop body are counted (a backward branch closes a loop): PTX, and with
``--sass`` the machine code (SASS) that the GPU issues, from the module's cubin disassembled by
``nvdisasm`` (on PATH, or from the pip package ``nvidia-cuda-nvdisasm``). PTX counts a division
or a square root as one instruction; SASS counts the ten to fifteen it takes. The smallest body
is the one per neighbour-list entry, or per candidate of the cell pass; a body the compiler
unrolled twice counts two entries. With ``--sass`` every kernel's static totals too: instructions,
global loads and stores (of a per-particle kernel, what it reads and writes once per particle).
"""

import argparse
import datetime
import glob
import os
import re
import shutil
import subprocess
import tempfile

import warp as wp

from warpsph.bench import VARIANTS
from warpsph.engine import kernels_of
from warpsph.params import resolve
from warpsph.provenance import commit
from warpsph.scenarios import get_scenario
from warpsph.studies import write_json

KERNELS = ("number_density", "force")
# per format: the kernel's first line, a label, a backward-branch target, an instruction line
FORMATS = {"ptx": (r"\.visible \.entry {}", re.compile(r"^(\$L__BB\d+_\d+):"),
                   re.compile(r"bra(?:\.uni)?\s+(\$L__BB\d+_\d+);"), re.compile(r"^\s*[^\s$/]")),
           "sass": (r"^\.text\.{}", re.compile(r"^(\.L_x_\d+):"), re.compile(r"BRA\s+`\((\.L_x_\d+)\)"),
                    re.compile(r"^\s+/\*[0-9a-f]+\*/"))}


def loop_bodies(code: str, kernel: str, fmt: str = "ptx") -> list:
    """Instruction counts of the loop bodies of the kernel whose name starts with ``kernel``
    (``fmt``: "ptx" or "sass"), in the order of their closing branches."""
    entry, label, branch, instruction = FORMATS[fmt]
    first = re.compile(entry.format(kernel))
    lines = code.split("\n")
    start = next(i for i, line in enumerate(lines) if first.search(line))
    next_kernel = re.compile(entry.format(""))
    end = next((i for i in range(start + 1, len(lines)) if next_kernel.search(lines[i])), len(lines))
    body = lines[start:end]
    labels = {m.group(1): i for i, line in enumerate(body) if (m := label.match(line))}
    counts = []
    for i, line in enumerate(body):
        m = branch.search(line)
        if m and labels.get(m.group(1), i) < i:
            n = sum(1 for s in body[labels[m.group(1)]:i + 1] if instruction.match(s))
            if n > 1:  # not the branch to itself that closes a cubin's kernel
                counts.append(n)
    return counts


def nvdisasm() -> str | None:
    """The path of nvdisasm: on PATH, or in the pip package nvidia-cuda-nvdisasm (None: neither)."""
    found = shutil.which("nvdisasm")
    if found is None:
        try:
            import nvidia
            found = next(iter(sorted(p for root in nvidia.__path__ for p in glob.glob(f"{root}/*/bin/nvdisasm"))), None)
        except ImportError:
            pass
    return found


def variant_code(name: str, arch: int, sass: bool) -> dict:
    """{format: code} of variant ``name``'s model module (3D), compiled for sm_``arch``."""
    options, scenario, overrides, terms = VARIANTS[name]
    sc = get_scenario(scenario)
    size = {"n_x": 8, "n_y": 8} if scenario == "slab" else {"n_side": 8}
    setup = sc.setup(resolve(sc.params, {"dim": 3, **size, **overrides}))
    model = setup.model.replace(terms=setup.model.terms + tuple(terms))
    module = kernels_of(model, options.get("search", "lists")).force.module
    code = {}
    with tempfile.TemporaryDirectory() as tmp:
        paths = wp.compile_aot_module(module, arch=arch, module_dir=tmp, use_ptx=True)
        code["ptx"] = "".join(open(p).read() for p in paths if str(p).endswith(".ptx"))
        if sass:
            paths = wp.compile_aot_module(module, arch=arch, module_dir=os.path.join(tmp, "cubin"), use_ptx=False)
            cubin = next(str(p) for p in paths if str(p).endswith(".cubin"))
            code["sass"] = subprocess.run([nvdisasm(), cubin], check=True, capture_output=True, text=True).stdout
    return code


def kernel_totals(sass: str) -> dict:
    """{kernel: [static SASS instructions, global loads, global stores]} of every kernel of a
    module's SASS, its name without Warp's hash: what a per-particle kernel reads and writes."""
    instruction = FORMATS["sass"][3]
    totals, name = {}, None
    for line in sass.split("\n"):
        m = re.match(r"^\.text\.(\w+?)(?:_[0-9a-f]{8})?_cuda_kernel_forward:", line)
        if m:
            name = m.group(1)
            totals[name] = [0, 0, 0]
        elif name and instruction.match(line):
            totals[name][0] += 1
            totals[name][1] += " LDG" in line
            totals[name][2] += " STG" in line
    return totals


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", default="continuity+graph,cells+continuity+graph")
    parser.add_argument("--arch", type=int, default=90)
    parser.add_argument("--sass", action="store_true", help="count the machine code too (needs nvdisasm)")
    parser.add_argument("--out", default=None, help="write the counts there (JSON, with their provenance)")
    args = parser.parse_args(argv)
    unknown = [v for v in args.variants.split(",") if v not in VARIANTS]
    if unknown:
        parser.error(f"--variants: {', '.join(unknown)} unknown; allowed: {', '.join(VARIANTS)}")
    if args.sass and nvdisasm() is None:
        parser.error("--sass needs nvdisasm: put it on PATH or pip install nvidia-cuda-nvdisasm")
    wp.config.quiet = True
    table = {"benchmark": "ptx", "commit": commit(), "date": datetime.datetime.now(datetime.timezone.utc).isoformat(
        timespec="seconds"), "device": f"sm_{args.arch} ({'PTX and SASS' if args.sass else 'PTX'} from Warp's "
             "NVRTC, no GPU)", "warp": wp.__version__, "arch": args.arch, "variants": {}}
    for name in args.variants.split(","):
        code = variant_code(name, args.arch, args.sass)
        table["variants"][name] = loops = {k: loop_bodies(code["ptx"], k) for k in KERNELS}
        if args.sass:
            loops["sass"] = {k: loop_bodies(code["sass"], k, "sass") for k in KERNELS}
            loops["sass_kernels"] = kernel_totals(code["sass"])
        for kernel in KERNELS:
            print(f"{name:<30} {kernel:<16} PTX per loop body (smallest: per entry): {loops[kernel]}"
                  + (f"; SASS {loops['sass'][kernel]}" if args.sass else ""))
        for kernel, (count, loads, stores) in loops.get("sass_kernels", {}).items():
            print(f"{name:<30} {kernel:<16} SASS {count} static instructions, {loads} global loads, {stores} stores")
    if args.out:
        write_json(args.out, table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
