"""Where a scene or a study is defined, found from the package's sources without importing the
others: a run then imports, and its code record (warpsph.provenance) holds, its own scene's and
study's modules only, so a scene or study added or changed leaves the stored results of the others
current."""

import ast
import functools
import importlib
import os
import pkgutil


@functools.cache
def index(package: str, call: str) -> dict:
    """{name: module} of every ``call("name", ...)`` written in the modules of ``package``."""
    found = {}
    for info in pkgutil.iter_modules(importlib.import_module(package).__path__):
        path = os.path.join(info.module_finder.path, info.name + ".py")
        if not os.path.isfile(path):
            continue
        with open(path) as f:
            tree = ast.parse(f.read(), path)
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and getattr(node.func, "id", None) == call and node.args
                    and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
                found[node.args[0].value] = f"{package}.{info.name}"
    return found


def import_defining(package: str, call: str, name: str, what: str):
    """The module of ``package`` that defines ``name``, imported; a clear error lists the names there are."""
    modules = index(package, call)
    if name not in modules:
        raise ValueError(f"unknown {what} {name!r}; available: {', '.join(sorted(modules))}")
    return importlib.import_module(modules[name])


def import_all(package: str, call: str) -> list:
    """Every module of ``package`` that defines a name, imported."""
    return [importlib.import_module(m) for m in sorted(set(index(package, call).values()))]
