"""Validation studies: parameter sweeps that keep their numbers as JSON and draw their charts.

    warpsph validate STUDY [--out docs/figures] [--device cpu] [--chart-only]

A study is ``compute(table, device, log)``, which fills ``table`` as it goes (so one stopped by a
time limit or a signal still keeps the rows it finished), and ``chart(tables, axes)``, which draws
from the tables of every device. ``run_study`` writes ``OUT/<study>.<device>.json`` (temporary
file, then rename) with the commit, the date, the device model and the study's parameters beside
the numbers, and ``OUT/<study>.png`` from every device's file found; ``--chart-only`` redraws it
(a GPU machine without matplotlib computes, a desktop draws). The study modules register
themselves here, one topic each.
"""

from dataclasses import dataclass
import datetime
import inspect
import json
import os
import signal
import time
from typing import Callable

import warp as wp

from warpsph import __version__
from warpsph.provenance import commit, device_name


@dataclass(frozen=True)
class Study:
    name: str
    compute: Callable  # compute(table, device, log)
    chart: Callable  # chart(tables, axes): the tables of every device, one row of ``panels`` axes
    panels: int = 1
    summary: Callable | None = None  # summary(table) -> [(check, measured, bound), ...]: its rows in the README


STUDIES: dict = {}


def register(name: str, compute, chart, panels: int = 1, summary=None):
    STUDIES[name] = Study(name, compute, chart, panels, summary)


def provenance(compute, device: str) -> dict:
    """Where a table comes from: study parameters (the compute function's defaults), commit, date,
    device and its model, warpsph and Warp versions."""
    parameters = {k: v.default for k, v in inspect.signature(compute).parameters.items()
                  if v.default is not inspect.Parameter.empty and k != "log"}
    return {"commit": commit(), "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "device": device, "device_name": device_name(device), "warpsph": __version__,
            "warp": wp.__version__, "parameters": parameters}


def write_json(path: str, table: dict):
    """``table`` as JSON at ``path`` (temporary file, then rename)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path + ".part", "w") as f:
        json.dump(table, f, indent=1, default=float)
    os.replace(path + ".part", path)


def json_files(name: str, out: str) -> list:
    """``OUT/<name>.<device>.json`` files, in name order."""
    return sorted(f for f in os.listdir(out) if f.startswith(name + ".") and f.endswith(".json")
                  and f[len(name) + 1:-5] and "." not in f[len(name) + 1:-5])


def draw(name: str, out: str, log=print):
    """The chart of study ``name`` from every ``OUT/<name>.<device>.json``."""
    from warpsph.plots import pyplot, save

    files = json_files(name, out)
    if not files:
        raise FileNotFoundError(f"no {name}.<device>.json in {out}: run the study first")
    tables = []
    for f in files:
        with open(os.path.join(out, f)) as fh:
            tables.append(json.load(fh))
    plt = pyplot()
    study = STUDIES[name]
    fig, ax = plt.subplots(1, study.panels, figsize=(6 * study.panels, 4.5), squeeze=False)
    study.chart(tables, ax[0])
    save(fig, os.path.join(out, f"{name}.png"))
    log(f"{name}: chart {os.path.join(out, name + '.png')} from {', '.join(files)}")


def _stop(signum, frame):
    raise SystemExit(f"stopped by signal {signum}")


def run_study(name: str, out: str, device: str, log=print) -> dict:
    """Compute study ``name`` on ``device``, write its JSON, draw its chart if matplotlib is there."""
    if name not in STUDIES:
        raise ValueError(f"unknown study {name!r}; available: {', '.join(sorted(STUDIES))}")
    study = STUDIES[name]
    table = {"study": name, **provenance(study.compute, device)}
    signal.signal(signal.SIGTERM, _stop)
    t0 = time.perf_counter()
    try:
        study.compute(table, device, log)
    finally:  # an interrupted study (Ctrl-C, SIGTERM from a time limit) keeps the rows it finished
        table["wall_s"] = time.perf_counter() - t0
        write_json(os.path.join(out, f"{name}.{device.replace(':', '')}.json"), table)
    try:
        draw(name, out, log)
    except RuntimeError as err:  # no matplotlib on this machine
        log(f"{name}: {err}; the numbers are in {out}/{name}.<device>.json (draw later with --chart-only)")
    log(f"{name}: done in {time.perf_counter() - t0:.0f} s")
    return table


from warpsph.studies import channels, diffusion, fluctuations, multiphase, porous, slip, taylor_green  # noqa: E402,F401  (they register)
