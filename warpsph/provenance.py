"""Where a result comes from: the commit of the code that made it, the code itself, and the device.

A stored result records ``code``, {repository path: git blob sha1} of the warpsph modules its
process had imported (``code()``), so that ``warpsph docs`` can tell, in any checkout and without
git, whether the code behind a result has changed since it was made (``changed``).
"""

import hashlib
import importlib.util
import os
import subprocess
import sys

import warp as wp

RESULTS = ("docs/figures/", "bench/results/")  # what the studies and benchmarks write: not the code


def commit() -> str:
    """The git commit of the warpsph source tree this runs from ("+changes" when it has uncommitted
    changes outside the stored results, RESULTS), else $WARPSPH_COMMIT (an installed copy, e.g. on a
    GPU machine), else "unknown"."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        rev = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                             check=True).stdout.strip()
        status = subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True).stdout.splitlines()
        dirty = [line[3:] for line in status if not line[3:].startswith(RESULTS)]
        return rev + ("+changes" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return os.environ.get("WARPSPH_COMMIT", "unknown")


def device_name(device) -> str:
    """The device's model (e.g. "NVIDIA H100 80GB HBM3", or the CPU's)."""
    return wp.get_device(device).name


def blob_sha1(path: str) -> str:
    """The git blob sha1 of the file at ``path`` (what ``git hash-object`` prints), without git."""
    with open(path, "rb") as f:
        data = f.read()
    return hashlib.sha1(b"blob %d\0" % len(data) + data).hexdigest()


def package_folders() -> list:
    """[(folder, its repository path)] of the installed package: ``warpsph.kernels`` is the
    repository's ``kernels/`` and ``warpsph.scenarios`` its ``scenarios/``, inside ``warpsph/`` or
    beside it (an editable install); nested folders first."""
    # found, not imported: the provenance of a result sits below the scenarios it records
    folders = [(os.path.dirname(os.path.abspath(importlib.util.find_spec(f"warpsph.{name}").origin)), name)
               for name in ("kernels", "scenarios")]
    return folders + [(os.path.dirname(os.path.abspath(__file__)), "warpsph")]


def repository_path(path: str, folders: list) -> str | None:
    """The repository path of the package file ``path``, or None for a file outside the package."""
    path = os.path.abspath(path)
    for folder, name in folders:
        if path.startswith(folder + os.sep):
            return "/".join([name] + os.path.relpath(path, folder).split(os.sep))
    return None


def code(files=None) -> dict:
    """{repository path: git blob sha1} of the package files ``files`` (default: those of the
    warpsph modules this process has imported), in path order."""
    if files is None:
        files = [getattr(m, "__file__", None) for m in list(sys.modules.values())]
    folders = package_folders()
    record = {}
    for f in files:
        path = repository_path(f, folders) if f and f.endswith(".py") and os.path.isfile(f) else None
        if path is not None:
            record[path] = blob_sha1(f)
    return dict(sorted(record.items()))


def package_files() -> list:
    """Every Python file of the package: the code of a tool whose runs go through other processes
    (``bench.agreement``: the command line of this tree)."""
    return sorted({os.path.join(d, f) for folder, _ in package_folders() for d, _, files in os.walk(folder)
                   for f in files if f.endswith(".py")})


def changed(record: dict, root: str) -> list:
    """The repository paths of ``record`` (``code()``) whose files under ``root`` differ or are gone."""
    return [path for path, sha in record.items()
            if not os.path.isfile(os.path.join(root, path)) or blob_sha1(os.path.join(root, path)) != sha]
