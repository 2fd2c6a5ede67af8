"""The README's tables of measured numbers, generated from the stored results.

    warpsph readme [--check]        # from the repository root

Each table stands in README.md between ``<!-- results: NAME -->`` and ``<!-- /results: NAME -->``
and is made here from the JSON files that the studies (``docs/figures/<study>.<device>.json``)
and the benchmarks (``bench/results/*.json``) write, each of which names the commit, the date, the
device model and the parameters it ran with. Every row says where its numbers come from; a row
of a result older than this version of warpsph says since when it has not been rerun.
``tests/test_readme.py`` fails when a table no longer matches its results.
"""

import glob
import json
import os
import re

from warpsph import __version__
from warpsph.studies import STUDIES, json_files

# the studies whose summaries make the validation table, in its order
VALIDATION = ("channel-convergence", "poiseuille-accuracy-speed", "equilibrium", "fdt-timestep", "nonlocal-errors",
              "slab-shapes", "young-laplace", "contact-angles", "contact-angles-r12", "drop-stability",
              "drop-accuracy-speed")
# the studies whose summaries make the solids table
SOLIDS = ("cylinder-array", "sphere-array", "disc-pack", "thermal-walls")
# ... and the slip table
SLIP = ("slip-channels", "slip-channels-order", "slip-startup-order", "slip-cylinders", "thermal-slip-walls")
MODERATE_RE = ("taylor-green-2d", "taylor-green-smoothing", "taylor-green-re1000", "taylor-green-stability",
               "taylor-green-3d", "pysph-taylor-green")
BLOCK = re.compile(r"(<!-- results: (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /results: (?P=name) -->)", re.S)


def version_tuple(version: str) -> tuple:
    return tuple(int(v) for v in version.split(".")[:3])


def source(table: dict, commit_key: str = "commit", device_key: str = "device_name") -> str:
    """Where a result comes from: device, commit, date; and whether this version has rerun it."""
    text = f"{table.get(device_key, '?')}, {table.get(commit_key, '?')}, {str(table.get('date', '?'))[:10]}"
    made_by = table.get("warpsph", "0.1.0")
    if version_tuple(made_by) < version_tuple(__version__):
        text += f"; not rerun since {table.get(commit_key, '?')} (v{made_by})"
    return text


def markdown(header: tuple, rows: list) -> str:
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(str(c).replace("|", "/") for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def load(path: str) -> dict:
    with open(path) as f:
        return json.load(f)


def study_rows(root: str, names) -> list:
    figures = os.path.join(root, "docs", "figures")
    rows = []
    for name in names:
        for f in json_files(name, figures):
            table = load(os.path.join(figures, f))
            command = table.get("command", f"warpsph validate {name}")
            rows += [(*row, f"`{command}` ({source(table)})") for row in STUDIES[name].summary(table)]
    return rows


def solids(root: str) -> str:
    return markdown(("check", "measured", "bound", "result of"), study_rows(root, SOLIDS))


def slip(root: str) -> str:
    return markdown(("check", "measured", "bound", "result of"), study_rows(root, SLIP))


def moderate_re(root: str) -> str:
    return markdown(("check", "measured", "bound", "result of"), study_rows(root, MODERATE_RE))


def validation(root: str) -> str:
    rows = study_rows(root, VALIDATION)
    for path in sorted(glob.glob(os.path.join(root, "bench", "results", "cpu_gpu_agreement_*.json"))):
        t = load(path)
        cases = t["cases"]
        rows.append(("CPU against GPU, final velocities: " + ", ".join(
            f"{k} ({c['steps']} steps)" for k, c in cases.items()), ", ".join(
            f"{c['max_dv_over_max_v']:.1e}" for c in cases.values()) + " relative", "float32",
            f"`python -m bench.compare_devices` ({t['gpu']} {t['gpu_commit']}, {t['cpu']} {t['cpu_commit']}, "
            f"{t['date'][:10]})"))
    return markdown(("check", "measured", "bound", "result of"), rows)


def engine(root: str) -> str:
    rows = []
    for path in sorted(glob.glob(os.path.join(root, "bench", "results", "agreement_*_vs_*.json"))):
        t = load(path)
        not_run = [n for n, r in t["runs"].items() if "error" in r]  # e.g. the ranks, where MPI is missing
        arrays = {n: [v for v in r.values() if isinstance(v, dict) and "max_relative" in v] for n, r in t["runs"].items()
                  if n not in not_run}
        bitwise = [n for n, values in arrays.items() if values and all(v["bitwise"] for v in values)]
        differ = {n: max(v["max_relative"] for v in values) for n, values in arrays.items() if n not in bitwise}
        rows.append((f"{t['this']} against {t['against']}: {len(arrays)} runs through the command line, every "
                     "result and the final positions and velocities",
                     f"{len(bitwise)} bitwise equal" + ("; largest relative difference of the others: " + ", ".join(
                         f"{n} {w:.1e}" for n, w in differ.items()) if differ else "")
                     + (f"; not run here: {', '.join(not_run)}" if not_run else ""),
                     f"`python -m bench.agreement --against {t['against']}` ({t['device']}, {t['date'][:10]})"))
    return markdown(("comparison", "result", "result of"), rows)


def speed(root: str) -> str:
    rows = []
    for path in sorted(glob.glob(os.path.join(root, "bench", "results", "ab_*.json"))):
        t = load(path)
        device = re.search(r"\((.*?)\)", t["device"]).group(1)
        example = t["median"]["warp example"]["this"]["ns_per_particle_step"]
        for variant, med in t["median"].items():
            if variant == "warp example":
                continue
            this, base = med["this"], med["baseline"]
            particles = t["runs"]["this"][0][variant]["particles"]  # the size measured
            rows.append((f"`{variant}`, 3D box of {particles:.0e}",
                         f"{this['ns_per_particle_step']:.2f} ns ({this['speedup']:.2f}x Warp's example, {example:.2f} ns)",
                         f"{this['ns_per_particle_step'] / base['ns_per_particle_step']:.3f}",
                         f"`python -m bench.ab` ({device}, {t['this']} against {t['baseline']}, {t['date'][:10]}, "
                         f"median of {t['repeats']})"))
    for path in sorted(glob.glob(os.path.join(root, "bench", "results", "solids_*.json"))):
        t = load(path)
        n = t["particles"]
        rows.append((f"cylinder array, {t['parameters']['n_diameter']} per diameter (2D, {n['cylinders']} particles), "
                     f"against a periodic fluid box of {n['box']} with the same fluid terms",
                     f"{t['median']['cylinders']:.2f} ns (box {t['median']['box']:.2f} ns)", f"{t['ratio']:.3f}",
                     f"`warpsph bench --solids {t['parameters']['n_diameter']}` ({t['device_name']}, {t['commit']}, "
                     f"{t['date'][:10]}, median of {t['parameters']['repeats']})"))
    for path in sorted(glob.glob(os.path.join(root, "bench", "results", "ensemble_*.json"))):
        t = load(path)
        q, n = t["parameters"], t["particles"]
        rows.append((f"batched ensemble: {q['members']} x `{q['case']}` ({n['ensemble']} particles), against one "
                     f"system of {n['one']} with the same terms",
                     f"{t['median']['ensemble']:.2f} ns (one system {t['median']['one']:.2f} ns)",
                     f"{t['ratio']:.3f}",
                     f"`warpsph bench --ensemble {q['case']} --members {q['members']}` ({t['device_name']}, "
                     f"{t['commit']}, {t['date'][:10]}, median of {q['repeats']})"))
    return markdown(("variant", "ns per particle-step", "against the baseline", "result of"), rows)


MAKERS = {"validation": validation, "engine": engine, "speed": speed, "solids": solids, "slip": slip,
          "moderate-re": moderate_re}


def update(text: str, root: str) -> str:
    """``text`` (a README) with every results block made anew from the stored results under ``root``."""
    def fill(match):
        name = match.group("name")
        if name not in MAKERS:
            raise ValueError(f"README block {name!r}: no such table; known: {', '.join(MAKERS)}")
        return match.group(1) + MAKERS[name](root) + match.group(4)

    return BLOCK.sub(fill, text)


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="warpsph readme", description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only say whether README.md is up to date")
    parser.add_argument("--root", default=".", help="the repository (default: here)")
    args = parser.parse_args(argv)
    path = os.path.join(args.root, "README.md")
    with open(path) as f:
        text = f.read()
    new = update(text, args.root)
    if args.check:
        print("README.md is up to date" if new == text else "README.md differs from its results: run warpsph readme")
        return 0 if new == text else 1
    if new != text:
        with open(path + ".part", "w") as f:
            f.write(new)
        os.replace(path + ".part", path)
    print(f"{path}: {len(BLOCK.findall(new))} tables from the stored results")
    return 0
