"""The measured numbers of the README and of docs/, generated from the stored results.

    warpsph docs [--check] [--root DIR]        # from the repository root

A page holds each generated table between ``<!-- results: NAME -->`` and ``<!-- /results: NAME -->``;
``docs/history.md`` is generated whole. The tables are made from the JSON files that the studies
(``docs/figures/<study>.<device>.json``) and the benchmarks (``bench/results/*.json``) write, each
of which names the commit, the date, the device model and the parameters it ran with.

A table's rows come in groups, one check each (a study's summary row, a benchmark variant at a
size, the engine against the commit before, ...). A page shows, of each group, the newest result
(by date, then file order) on each device class, CPU and GPU; every older one goes to the history
page. A result records the code that made it (``code``: the git blob sha1 of each module its
process imported, ``warpsph.provenance.code``); a row whose code has changed in this tree since
says so, and a row of a result made before results kept that record says it cannot be verified.
``--check`` makes every page anew and exits 1 naming each that differs.
"""

from dataclasses import dataclass
import glob
import json
import os
import re
from typing import Callable

from warpsph.provenance import changed
from warpsph.studies import get_study, json_files

BLOCK = re.compile(r"(<!-- results: (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /results: (?P=name) -->)", re.S)
HISTORY = "docs/history.md"
CLASSES = ("CPU", "GPU")
NOT_RECORDED = "made before code records"
CODE_CHANGED = "code changed since: rerun"


@dataclass
class Result:
    """One stored result: where it comes from, and its rows ``(check, cells...)``."""
    command: str
    device: str  # the model, e.g. "NVIDIA H200"
    commit: str
    date: str
    rows: list
    path: str = ""  # repository path of its JSON file
    flag: str = ""  # NOT_RECORDED, CODE_CHANGED or ""

    def __post_init__(self):  # a full hash (a run named by WARPSPH_COMMIT) as its short form
        self.commit = self.commit[:7] if re.fullmatch(r"[0-9a-f]{40}", self.commit) else self.commit

    @property
    def kind(self) -> str:
        """The device class."""
        return "CPU" if self.device.lower().startswith("cpu") else "GPU"

    def device_cell(self) -> str:
        return "CPU" if self.kind == "CPU" else f"GPU ({self.device})"

    def source(self, flag: bool = True) -> str:
        note = f"; {self.flag}" if flag and self.flag else ""
        return f"`{self.command}` ({self.commit}, {self.date[:10]}{note})"


@dataclass
class Table:
    title: str
    header: tuple  # the check's column and the measured ones; the device's and the source's follow
    results: list
    order: Callable | None = None  # sort key of a check (default: the order the checks first appear in)

    def groups(self) -> list:
        """[(check, {device class: [(result, row), ...] newest first (date, then file order)})]."""
        seen = {}
        for index, result in enumerate(self.results):
            for row in result.rows:
                seen.setdefault(row[0], {}).setdefault(result.kind, []).append((result.date, index, result, row))
        checks = sorted(seen, key=self.order) if self.order else list(seen)
        return [(check, {kind: [(r, row) for *_, r, row in sorted(seen[check][kind], key=lambda e: e[:2], reverse=True)]
                         for kind in CLASSES if kind in seen[check]}) for check in checks]

    def markdown(self, current: bool = True) -> str:
        """The newest row of each check per device class (``current``), or every older one."""
        rows = [(*row, r.device_cell(), r.source(flag=current))
                for _, by_kind in self.groups() for kind in CLASSES
                for r, row in (by_kind.get(kind, [])[:1] if current else by_kind.get(kind, [])[1:])]
        return markdown((*self.header, "device", "result of"), rows)


def markdown(header: tuple, rows: list) -> str:
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(str(c).replace("|", "/") for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def load(path: str) -> dict:
    with open(path) as f:
        return json.load(f)


def flag(table: dict, root: str) -> str:
    """Whether the code behind a result is this tree's: its records (``code``; a comparison of two
    devices also ``gpu_code``) against the files under ``root``."""
    records = [table[k] for k in ("code", "gpu_code") if table.get(k)]
    if not records:
        return NOT_RECORDED
    return CODE_CHANGED if any(changed(record, root) for record in records) else ""


def results(root: str, paths: list, make: Callable) -> list:
    """The Result ``make(table)`` of each JSON file ``paths`` (under ``root``) that makes one."""
    out = []
    for path in paths:
        table = load(os.path.join(root, path))
        result = make(table)
        if result is not None:
            result.path, result.flag = path, flag(table, root)
            out.append(result)
    return out


def bench_results(root: str, pattern: str, make: Callable) -> list:
    """The Results of the ``bench/results/`` files matching ``pattern``, in name order."""
    return results(root, sorted(os.path.relpath(p, root) for p in glob.glob(os.path.join(root, "bench", "results",
                                                                                         pattern))), make)


def study_results(root: str, names, make: Callable | None = None) -> list:
    """The Results of each ``docs/figures/<study>.<device>.json`` of the studies ``names``; rows
    ``make(table)`` or the study's summary."""
    figures = os.path.join(root, "docs", "figures")
    out = []
    for name in names:
        def result(table, name=name):
            return Result(table.get("command", f"warpsph validate {name}"),
                          table["device_name"] if table["device"].startswith("cuda") else "CPU", table["commit"],
                          str(table["date"]), (make or get_study(name).summary)(table))

        out += results(root, [f"docs/figures/{f}" for f in json_files(name, figures)] if os.path.isdir(figures)
                       else [], result)
    return out


def study_table(title: str, names: tuple) -> Callable:
    return lambda root: Table(title, ("check", "measured", "bound"), study_results(root, names))


def size(n: float) -> str:
    """A particle count as 1e6, 3e4, ..."""
    return f"{n:.0e}".replace("e+0", "e").replace("e+", "e")


def by_size(check: str) -> float:
    """The particle count a speed check names ("... of 1e6"), to order the rows by."""
    return float(re.search(r"of (\d+e\d+)", check).group(1))


def ns(t: float) -> str:
    return f"{t:.3g} ns" if t < 1000 else f"{t:.0f} ns"


def ab(table: dict) -> Result:
    device = re.search(r"\((.*?)\)", table["device"]).group(1)
    example = table["median"]["warp example"]["this"]["ns_per_particle_step"]
    rows = []
    for variant, med in table["median"].items():
        if variant == "warp example":
            continue
        this, base = med["this"], med["baseline"]
        particles = table["runs"]["this"][0][variant]["particles"]
        rows.append((f"`{variant}`, 3D box of {size(particles)}",
                     f"{ns(this['ns_per_particle_step'])} ({this['speedup']:.2f}x Warp's example, {ns(example)})",
                     f"{this['ns_per_particle_step'] / base['ns_per_particle_step']:.3f}"))
    sizes = f"--size {table['size']}" if "size" in table else f"--sizes {table['sizes']}"  # before it took one size
    return Result(f"python -m bench.ab --baseline-commit {table['baseline']} {sizes} --steps {table['steps']} "
                  f"--repeats {table['repeats']}", device, table["this"], table["date"], rows)


def box(table: dict) -> Result | None:
    if table.get("benchmark") != "box":
        return None
    q = table["parameters"]
    where = ", set up on the device" if q.get("on_device") else ""
    rows = [(f"`{r['variant']}`, {q['dim']}D box of {size(r['particles'])}{where}",
             f"{ns(r['ns_per_particle_step'])} ({ns(r['ns_between_builds'])} between list builds)",
             "1x" if r["variant"] == "warp example" else f"{r['speedup']:.2f}x",
             f"{r['held_bytes_per_particle']:.0f} B" + (f" ({r['peak_bytes_per_particle']:.0f} B at the pool's peak)"
                                                        if r["peak_bytes_per_particle"] else ""))
            for r in table["rows"]]
    command = (f"warpsph bench --dim {q['dim']} --sizes {','.join(size(n) for n in q['sizes'])} --steps {q['steps']} "
               f"--variants {','.join(q['variants'])}" + (" --on-device" if q.get("on_device") else ""))
    return Result(command, table["device_name"], table["commit"], table["date"], rows)


def scene(table: dict) -> Result:
    q, n = table["parameters"], table["particles"]
    if table["benchmark"] == "solids":
        row = (f"cylinder array, {q['n_diameter']} per diameter (2D, {n['cylinders']} particles), against a periodic "
               f"fluid box of {n['box']} with the same fluid terms",
               f"{ns(table['median']['cylinders'])} (box {ns(table['median']['box'])})", f"{table['ratio']:.3f}")
        command = f"warpsph bench --solids {q['n_diameter']}"
    else:
        row = (f"batched ensemble: {q['members']} x `{q['case']}` ({n['ensemble']} particles), against one system "
               f"of {n['one']} with the same terms",
               f"{ns(table['median']['ensemble'])} (one system {ns(table['median']['one'])})", f"{table['ratio']:.3f}")
        command = f"warpsph bench --ensemble {q['case']} --members {q['members']}"
    return Result(command, table["device_name"], table["commit"], table["date"], [row])


def scenes(root: str) -> Table:
    return Table("Scenes against a fluid box", ("scene", "ns per particle-step", "ratio"),
                 bench_results(root, "solids_*.json", scene) + bench_results(root, "ensemble_*.json", scene))


def agreement(table: dict) -> Result:
    not_run = [n for n, r in table["runs"].items() if "error" in r]  # e.g. the ranks, where MPI is missing
    arrays = {n: [v for v in r.values() if isinstance(v, dict) and "max_relative" in v]
              for n, r in table["runs"].items() if n not in not_run}
    bitwise = [n for n, values in arrays.items() if values and all(v["bitwise"] for v in values)]
    differ = {n: max(v["max_relative"] for v in values) for n, values in arrays.items() if n not in bitwise}
    return Result(f"python -m bench.agreement --against {table['against']}", "CPU", table["this"], table["date"],
                  [("the same runs through the command line against an earlier commit: every result, the final "
                    "positions and velocities",
                    f"{table['this']} against {table['against']}: {len(bitwise)} of {len(arrays)} runs bitwise equal"
                    + ("; largest relative difference of the others: " + ", ".join(
                        f"{n} {w:.1e}" for n, w in differ.items()) if differ else "")
                    + (f"; not run: {', '.join(not_run)}" if not_run else ""))])


def devices(table: dict) -> Result:
    return Result("python -m bench.compare_devices", table["gpu"],
                  f"GPU {table['gpu_commit']}, CPU {table['cpu_commit']}", table["date"],
                  [("CPU against GPU: the final velocities of the same runs", ", ".join(
                      f"{k} ({c['steps']} steps) {c['max_dv_over_max_v']:.1e}" for k, c in table["cases"].items())
                    + " relative", "float32")])


TABLES = {  # name: the table's maker
    "channels": study_table("Channel flows and walls", ("channel-convergence", "poiseuille-accuracy-speed",
                                                        "thermal-walls")),
    "devices": lambda root: Table("CPU against GPU", ("check", "measured", "bound"),
                                  bench_results(root, "cpu_gpu_agreement_*.json", devices)),
    "fluctuations": study_table("Fluctuating hydrodynamics", ("equilibrium", "fdt-timestep")),
    "nonlocal": study_table("Nonlocal diffusion", ("nonlocal-errors",)),
    "solute": study_table("The solute at walls, in a fluid at kB T, and its buoyancy", ("solute-walls", "solute-modes",
                                                                                       "internal-waves")),
    "multiphase": study_table("Multiphase flow", ("slab-shapes", "young-laplace", "contact-angles",
                                                  "contact-angles-r12", "contact-angles-slip", "grain-angles",
                                                  "drop-stability", "drop-accuracy-speed", "interface-temperature", "kirkwood-buff-3d",
                                                  "kirkwood-buff-resolution", "surface-tension-temperature",
                                                  "capillary-waves", "capillary-waves-3d")),
    "giant-fluctuations": study_table("Giant fluctuations", ("giant-fluctuations",)),
    "open-channel": study_table("Open boundaries", ("open-channel",)),
    "free-surface": study_table("Free surfaces", ("free-surface-tension",)),
    "viscosity": study_table("Two fluids of different viscosity", ("layered-channels", "rayleigh-taylor")),
    "solids": study_table("Flow through solids", ("cylinder-array", "sphere-array", "disc-pack")),
    "motion": study_table("Walls that move along themselves", ("cavity", "taylor-couette")),
    "slip": study_table("Navier slip", ("slip-channels", "slip-channels-order", "slip-startup-order",
                                        "slip-cylinders", "thermal-slip-walls")),
    "moderate-re": study_table("Moderate Reynolds number", ("taylor-green-2d", "taylor-green-smoothing",
                                                            "taylor-green-re1000", "taylor-green-stability",
                                                            "taylor-green-3d", "pysph-taylor-green")),
    "speed-box": lambda root: Table("`warpsph bench`: the periodic box", ("variant", "time per particle-step",
                                    "against Warp's example", "memory per particle"),
                                    bench_results(root, "[!e]*.json", box), order=by_size),
    "speed-ab": lambda root: Table("This tree against an earlier one (`bench.ab`)",  # cpu_ab_*: a ratio only
                                   ("variant", "ns per particle-step", "this / the earlier"),
                                   bench_results(root, "ab_*.json", ab), order=by_size),
    "speed-scenes": scenes,
    "engine": lambda root: Table("The engine against earlier commits", ("comparison", "result"),
                                 bench_results(root, "agreement_*_vs_*.json", agreement)),
}

# the scenario table of the README: a reference per scenario until its default run's checks name theirs
REFERENCES = {
    "poiseuille": "Morris, Fox and Zhu (1997) series",
    "couette": "Morris et al. (1997) series",
    "box": "momentum conservation",
    "thermal_box": "equipartition; modes decay as exp(-nu k^2 t)",
    "concentration_box": "S_cc(k) = C0 (1 - C0) / N_m",
    "nonlocal_diffusion": "analytic solutions",
    "slab": "Kirkwood-Buff sigma",
    "drop": "Young-Laplace dp = sigma / R",
    "wall_drop": "Young's law, theta0",
    "layers": "dP/dy = -rho g",
    "cylinder_array": "Sangani and Acrivos (1982) K",
    "sphere_array": "Zick and Homsy (1982) K",
    "disc_pack": "Darcy: K independent of F",
    "thermal_channel": "kinetic temperature = kB T",
    "taylor_green": "exp(-t/T) (2D); spectral DNS (3D)",
}


def verdicts(table: dict) -> list:
    """(`name`, PASS or FAIL with what failed, the checks' references) of each scenario's default run."""
    rows = []
    for name, row in table["scenarios"].items():
        checks = row["checks"]
        failed = [c for c in checks if not c["passed"]]
        verdict = ("no check" if not checks else "PASS" if not failed else "FAIL: " + "; ".join(
            f"{c['quantity']} {c['value']:.3g} > {c['bound']:.3g}" for c in failed))
        rows.append((f"`{name}`", verdict, "; ".join(dict.fromkeys(c["reference"] for c in checks))))
    return rows


def scenario_table(root: str) -> Table:
    return Table("Every scenario's default run", ("scenario", "verdict", "reference"),
                 study_results(root, ("defaults",), verdicts))


def scenarios_markdown(table: Table, references: bool = True) -> str:
    """The scenario table: name, what it shows, its reference (``references``), today's verdict per
    device class (the README's leaves the references to docs/index.md's)."""
    from warpsph.scenarios import SCENARIOS

    found = dict(table.groups())
    rows = []
    for name, scenario in SCENARIOS.items():
        by_kind = found.get(f"`{name}`", {})
        newest = [(kind, *by_kind[kind][0]) for kind in CLASSES if kind in by_kind]
        reference = next((row[2] for _, _, row in newest if row[2]), REFERENCES.get(name, ""))
        verdict = "; ".join(f"{kind}: {row[1]} ({r.commit}, {r.date[:10]}{'; ' + r.flag if r.flag else ''})"
                            for kind, r, row in newest) or "not run"
        rows.append((f"`{name}`", scenario.doc, *((reference,) if references else ()), verdict))
    return markdown(("scenario", "what it shows", *(("reference",) if references else ()),
                     "verdict of `warpsph validate defaults`"), rows)


def pages(root: str) -> list:
    """The repository paths of the pages with generated tables: README.md and docs/*.md."""
    found = ["README.md"] + sorted(os.path.relpath(p, root) for p in glob.glob(os.path.join(root, "docs", "*.md")))
    return [p for p in found if p != HISTORY]


def generate(root: str) -> dict:
    """{repository path: text} of every page made anew from the stored results under ``root``."""
    tables, where, out = {}, {}, {}
    for page in pages(root):
        with open(os.path.join(root, page)) as f:
            text = f.read()

        def fill(match, page=page):
            name = match.group("name")
            if name == "scenarios":
                tables[name] = scenario_table(root)
                body = scenarios_markdown(tables[name])
            elif name == "scenarios-brief":  # the README's: the same verdicts, without the references
                body = scenarios_markdown(scenario_table(root), references=False)
            elif name in TABLES:
                tables[name] = TABLES[name](root)
                body = tables[name].markdown()
            else:
                raise ValueError(f"{page}: results block {name!r}: no such table; known: scenarios, scenarios-brief, "
                                 + ", ".join(TABLES))
            if name in where:
                raise ValueError(f"results block {name!r} on {where[name]} and on {page}")
            where[name] = page
            return match.group(1) + body + match.group(4)

        out[page] = BLOCK.sub(fill, text)
    out[HISTORY] = history(tables, where)
    return out


def history(tables: dict, where: dict) -> str:
    """docs/history.md: every result that a newer one of its check and device class replaced."""
    parts = ["# History\n\nGenerated by `warpsph docs` from the stored results: each row is a result that a newer one "
             "of the same check on the same device class replaced on its page. Every result stays in its JSON file.\n"]
    for name, table in tables.items():
        body = table.markdown(current=False)
        if body.count("\n") > 2:
            page = os.path.relpath(where[name], "docs")
            parts.append(f"## {table.title}\n\nFrom [{page}]({page}).\n\n{body}")
    return "\n".join(parts)


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="warpsph docs", description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only say whether every page is up to date")
    parser.add_argument("--root", default=".", help="the repository (default: here)")
    args = parser.parse_args(argv)
    made = generate(args.root)
    stale = []
    for page, text in made.items():
        path = os.path.join(args.root, page)
        if os.path.exists(path):
            with open(path) as f:
                if f.read() == text:
                    continue
        stale.append(page)
        if not args.check:
            with open(path + ".part", "w") as f:
                f.write(text)
            os.replace(path + ".part", path)
    if args.check:
        print(f"differ from their results: {', '.join(stale)}; run warpsph docs" if stale else
              f"{len(made)} pages up to date")
        return 1 if stale else 0
    print(f"{len(made)} pages from the stored results; rewritten: {', '.join(stale) or 'none'}")
    return 0
