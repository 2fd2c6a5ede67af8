"""The registry of validation studies and what they share: their parameters, their runs (each
kept and read back, or continued from its checkpoint), their stored results and charts
(warpsph.studies says how a study is run)."""

from dataclasses import dataclass
import datetime
import hashlib
import inspect
import json
import os
import shutil
import signal
import tempfile
import time
import tomllib
from typing import Callable

import h5py
import numpy as np
import warp as wp

from warpsph import __version__
from warpsph.discovery import import_all, import_defining
from warpsph.io import read_checkpoint
from warpsph.params import ParameterError, resolve
from warpsph.provenance import code, commit, device_name
from warpsph.run import run
from warpsph.scenarios import get_scenario


@dataclass(frozen=True)
class Study:
    name: str
    compute: Callable  # compute(table, device, log, **parameters)
    chart: Callable  # chart(tables, axes): the tables of every device, one row of ``panels`` axes
    panels: int = 1
    summary: Callable | None = None  # summary(table) -> [(check, measured, bound), ...]: its rows in the README


STUDIES: dict = {}
_work: str | None = None  # the folder of the running study's runs (run_study's ``work``), or None


def register(name: str, compute, chart, panels: int = 1, summary=None):
    STUDIES[name] = Study(name, compute, chart, panels, summary)


def get_study(name: str) -> Study:
    """The study called ``name``, only its module imported (warpsph.discovery); a clear error lists
    the ones there are."""
    if name not in STUDIES:
        import_defining("warpsph.studies", "register", name, "study")
    return STUDIES[name]


def all_studies() -> dict:
    """{name: Study} of every study (each module imported)."""
    import_all("warpsph.studies", "register")
    return STUDIES


def work_folder() -> str | None:
    """The running study's folder of kept runs (``run_study(..., work=DIR)``), or None."""
    return _work


def study_value(name: str, text: str, parameter: inspect.Parameter):
    """A ``--set NAME=VALUE`` value of the study parameter ``parameter``, of its annotation's type or
    else its default's: comma-separated numbers for a tuple, true or false, a number, an integer,
    or text."""
    annotated = parameter.annotation is not inspect.Parameter.empty
    kind = str(parameter.annotation) if annotated else type(parameter.default).__name__

    def number(word):
        try:
            return int(word)
        except ValueError:
            try:
                return float(word)
            except ValueError:
                raise ParameterError(f"--set {name}={text}: {word!r} is not a number") from None

    if "tuple" in kind:
        return tuple(number(w) for w in text.split(","))
    if "bool" in kind:
        if text not in ("true", "false"):
            raise ParameterError(f"--set {name}={text}: allowed: true, false")
        return text == "true"
    if "float" in kind:
        return float(number(text))
    if "int" in kind:
        value = number(text)
        if not isinstance(value, int):
            raise ParameterError(f"--set {name}={text}: allowed: an integer")
        return value
    return text


def keyword_parameters(compute) -> dict:
    """{name: inspect.Parameter} of a study's parameters: its keyword arguments with defaults, but ``log``."""
    return {k: v for k, v in inspect.signature(compute).parameters.items()
            if v.default is not inspect.Parameter.empty and k != "log"}


def study_parameters(compute, settings) -> dict:
    """The keyword parameters that ``--set NAME=VALUE`` strings give ``compute``, checked against
    its signature."""
    allowed = keyword_parameters(compute)
    values = {}
    for setting in settings or ():
        name, sep, text = setting.partition("=")
        if not sep or name not in allowed:
            raise ParameterError(f"--set {setting!r}: expected NAME=VALUE with NAME one of this study's parameters "
                                 f"({', '.join(allowed)})")
        values[name] = study_value(name, text, allowed[name])
    return values


def provenance(compute, device: str, values: dict) -> dict:
    """Where a table comes from: study parameters (the compute function's defaults, with
    ``values`` set), commit, date, device and its model, warpsph and Warp versions."""
    parameters = {k: v.default for k, v in keyword_parameters(compute).items()}
    return {"commit": commit(), "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "device": device, "device_name": device_name(device), "warpsph": __version__,
            "warp": wp.__version__, "parameters": {**parameters, **values}}


NAME_LIMIT = 200  # characters of a run's folder name (file systems allow 255)


def run_name(scenario: str, overrides: dict) -> str:
    """The folder name of a study's run: scenario and overrides, e.g. ``cylinder_array,mach=0.05,n_diameter=80``,
    or, where that is longer than NAME_LIMIT, the scenario and a digest of it."""
    def text(v):
        return ":".join(map(str, v)) if isinstance(v, (tuple, list)) else str(v)

    name = ",".join([scenario] + [f"{k}={text(v)}" for k, v in sorted(overrides.items())])
    if len(name) <= NAME_LIMIT:
        return name
    # too long for a file name (output times, say): the scenario and a digest of the rest
    return f"{scenario},{hashlib.sha1(name.encode()).hexdigest()[:16]}"


def read_run(folder: str, scenario) -> dict | None:
    """The results, steps, wall time and time per step (s, of its last stretch: a continued run's)
    of the complete run of ``scenario`` in ``folder``, or None."""
    path = os.path.join(folder, f"{scenario.name}.h5")
    if not os.path.exists(path):
        return None
    with h5py.File(path, "r") as f:
        attrs = f["parameters"].attrs
        out = {k: np.asarray(f["results"][k][()]).tolist() for k in f["results"]}
        out["checks"] = json.loads(attrs.get("checks", "[]"))
        out.update(wall_s=float(attrs["wall_time"]), steps=int(attrs["checkpoint_step"]),
                   step_s=float(attrs["wall_time"]) / max(int(attrs.get("timed_steps", attrs["checkpoint_step"])), 1))
    return out


def run_case(scenario_name: str, overrides: dict, device: str, log, keep: str | None = None) -> dict:
    """One run of a study: its results (lists), overrides, wall time (s), steps, time per step (s)
    and the commit that ran it (or last continued it). Under ``run_study(..., work=DIR)`` its files
    stay in DIR: a complete run there with the same parameters is read back, a stopped one
    continues from its checkpoint. ``keep``: copy its H5MD file there (temporary file, then
    rename)."""
    scenario = get_scenario(scenario_name)
    with tempfile.TemporaryDirectory() as tmp:
        folder = os.path.join(_work, run_name(scenario_name, overrides)) if _work else tmp
        setup, ckpt = (os.path.join(folder, f"{scenario.name}.{ext}") for ext in ("toml", "checkpoint.h5"))
        params = json.loads(json.dumps(resolve(scenario.params, overrides)))
        saved = read_checkpoint(ckpt)[3] if os.path.exists(ckpt) else None
        out = read_run(folder, scenario) if saved == params else None
        if out is not None:
            log(f"{scenario_name} {overrides}: read back from {folder}")
        else:
            restart = ckpt if saved == params else None
            if restart is not None:
                log(f"{scenario_name} {overrides}: continued from the checkpoint in {folder}")
            elif saved is not None:
                log(f"{scenario_name} {overrides}: the parameters in {folder} differ; run again")
            first = read_checkpoint(restart)[1] if restart else 0
            res = run(scenario, overrides, out_dir=folder, device=device, restart=restart, quiet=True,
                      log=lambda *_: None)
            out = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in res.results.items()}
            out["checks"] = [c.as_dict() for c in res.checks]
            out.update(wall_s=res.wall_time, steps=res.steps, step_s=res.wall_time / max(res.steps - first, 1))
        out.update(overrides=overrides, commit=commit())
        if os.path.exists(setup):  # a particle flow's set-up names the commit that ran it
            with open(setup, "rb") as f:
                out["commit"] = tomllib.load(f)["warpsph"]["commit"]
        if keep:
            os.makedirs(os.path.dirname(os.path.abspath(keep)), exist_ok=True)
            shutil.copyfile(os.path.join(folder, f"{scenario.name}.h5"), keep + ".part")
            os.replace(keep + ".part", keep)
    return out


def write_json(path: str, table: dict):
    """``table`` as JSON at ``path`` (temporary file, then rename), with ``code``, the record of the
    warpsph modules this process imported (``provenance.code``), unless it has one."""
    table.setdefault("code", code())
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
    study = get_study(name)
    fig, ax = plt.subplots(1, study.panels, figsize=(6 * study.panels, 4.5), squeeze=False)
    study.chart(tables, ax[0])
    save(fig, os.path.join(out, f"{name}.png"))
    log(f"{name}: chart {os.path.join(out, name + '.png')} from {', '.join(files)}")


def _stop(signum, frame):
    raise SystemExit(f"stopped by signal {signum}")


def run_study(name: str, out: str, device: str, log=print, settings=(), work: str | None = None) -> dict:
    """Compute study ``name`` on ``device`` with its parameters changed by ``settings``
    (``NAME=VALUE`` strings), write its JSON, draw its chart if matplotlib is there. ``work``: keep
    its runs in ``work/<study>.<device>/`` (run_case)."""
    global _work
    study = get_study(name)
    values = study_parameters(study.compute, settings)
    table = {"study": name, **provenance(study.compute, device, values),
             "command": " ".join([f"warpsph validate {name}"] + [f"--set {s}" for s in settings or ()])}
    signal.signal(signal.SIGTERM, _stop)
    t0 = time.perf_counter()
    _work = os.path.join(work, f"{name}.{device.replace(':', '')}") if work else None
    try:
        study.compute(table, device, log, **values)
    finally:  # an interrupted study (Ctrl-C, SIGTERM from a time limit) keeps the rows it finished
        _work = None
        table["wall_s"] = time.perf_counter() - t0
        write_json(os.path.join(out, f"{name}.{device.replace(':', '')}.json"), table)
    try:
        draw(name, out, log)
    except RuntimeError as err:  # no matplotlib on this machine
        log(f"{name}: {err}; the numbers are in {out}/{name}.<device>.json (draw later with --chart-only)")
    log(f"{name}: done in {time.perf_counter() - t0:.0f} s")
    return table
