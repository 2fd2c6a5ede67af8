"""The layout of the code (docs/design.md, "Sizes and dependencies"): no function over 80 lines and
no module over 400 under warpsph/, kernels/ and scenarios/ but those the design page lists with a
reason; the imports between warpsph's modules make no circle and none runs from a lower layer back
up (farm-studio is not on this machine: the graph of the import statements stands in for it)."""

import ast
import pathlib
import re

REPO = pathlib.Path(__file__).resolve().parent.parent
FOLDERS = {"warpsph": "warpsph", "kernels": "warpsph.kernels", "scenarios": "warpsph.scenarios"}
FUNCTION_LINES, MODULE_LINES = 80, 400
# the layers, lowest first: a module imports from its own layer and those below only
LAYERS = [
    ["warpsph.kernels"],
    ["warpsph.params", "warpsph.domain", "warpsph.analytic", "warpsph.io", "warpsph.options", "warpsph.measure",
     "warpsph.plots", "warpsph.progress", "warpsph.schedule", "warpsph.members", "warpsph.pairwise_parameters",
     "warpsph.geometry", "warpsph.parallel.launch", "warpsph.interface_modes", "warpsph.discovery",
     "warpsph.grain_angle", "warpsph.oscillations", "warpsph.giant_fluctuations"],
    ["warpsph.engine", "warpsph.terms", "warpsph.plan", "warpsph.model", "warpsph.state", "warpsph.neighbours",
     "warpsph.nonlocal_diffusion", "warpsph.parallel.decomposition", "warpsph.parallel.whole", "warpsph.memory"],
    ["warpsph.solver", "warpsph.diagnostics", "warpsph.parallel.halo", "warpsph.startup"],
    ["warpsph.scenario", "warpsph.scenarios"],
    ["warpsph.provenance", "warpsph.output", "warpsph.run"],
    ["warpsph.ensemble", "warpsph.render", "warpsph.info", "warpsph.studies", "warpsph.bench", "warpsph.docs",
     "warpsph.cli"],
]


def modules() -> dict:
    """module name -> its file, for every module of the package (kernels/ and scenarios/ by their installed names)."""
    out = {}
    for folder, package in FOLDERS.items():
        for path in (REPO / folder).rglob("*.py"):
            parts = [p for p in path.relative_to(REPO / folder).with_suffix("").parts if p != "__init__"]
            if folder == "warpsph" and parts and parts[0] in ("kernels", "scenarios"):
                continue
            out[".".join([package, *parts])] = path
    return out


def body_lines(node) -> int:
    lines = node.end_lineno - node.lineno + 1
    first = node.body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        lines -= first.end_lineno - first.lineno + 1
    return lines


def exceptions() -> set:
    """The places docs/design.md lists, with a reason, as longer than the limits."""
    page = (REPO / "docs" / "design.md").read_text()
    table = page.split("<!-- size exceptions -->")[1].split("<!-- /size exceptions -->")[0]
    return {m.group(1) for m in re.finditer(r"^\| `([^`]+)` \| \d+ \| .+\|$", table, flags=re.M)}


def test_no_function_over_80_lines_and_no_module_over_400_but_those_listed_with_a_reason():
    listed, found = exceptions(), set()
    for name, path in modules().items():
        text = path.read_text()
        where = str(path.relative_to(REPO))
        if len(text.splitlines()) > MODULE_LINES:
            found.add(where)
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and body_lines(node) > FUNCTION_LINES:
                found.add(f"{where}:{node.name}")
    assert found <= listed, f"over the limits and not listed in docs/design.md: {sorted(found - listed)}"
    assert listed <= found, f"listed in docs/design.md but within the limits now: {sorted(listed - found)}"


def imports() -> dict:
    """module -> the package's modules it imports (module level and inside functions alike)."""
    mods = modules()
    graph = {}
    for name, path in mods.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            deps |= {t for t in targets if t in mods and t != name}
        graph[name] = deps
    return graph


def layer(module: str) -> int:
    best = max((prefix for row in LAYERS for prefix in row if module == prefix or module.startswith(prefix + ".")),
               key=len, default=None)
    assert best is not None or module == "warpsph", f"{module}: in no layer of tests/test_layout.py"
    return -1 if best is None else next(k for k, row in enumerate(LAYERS) if best in row)


def test_the_imports_make_no_circle_and_none_runs_back_up():
    graph = imports()
    back_up = sorted((a, b) for a, deps in graph.items() for b in deps if layer(b) > layer(a))
    assert not back_up, f"imports from a lower layer up: {back_up}"
    # a circle: a module that reaches itself (depth-first search from each)
    circles = []
    for start in graph:
        seen, stack = set(), list(graph[start])
        while stack:
            m = stack.pop()
            if m == start:
                circles.append(start)
                break
            if m not in seen:
                seen.add(m)
                stack.extend(graph[m])
    assert not circles, f"modules on a circle of imports: {sorted(circles)}"
