"""``warpsph info RUN.h5``: what a run file holds, and whether the run completed."""

import json
import os
import shlex

import numpy as np

from warpsph.render import open_run, read
from warpsph.scenario import Check

STATUS = {
    "complete": "complete",
    "running": "interrupted (the process stopped while the run was going)",
    "stopped": "stopped on request before the end",
    "unstable": "stopped: unstable",
}


def changed_parameters(scenario: str, values: dict) -> dict:
    """The parameters that differ from the scenario's defaults, as --set strings."""
    from warpsph.scenarios import SCENARIOS

    if scenario not in SCENARIOS:
        return {}
    out = {}
    for name, param in SCENARIOS[scenario].params.items():
        default = json.loads(json.dumps(param.default))
        if name in values and values[name] != default:
            v = values[name]
            out[name] = ",".join(map(repr, v)) if isinstance(v, list) else str(v)
    return out


def continue_command(path: str) -> str | None:
    """The command that continues the stopped run of the file ``path`` (its NAME.h5.part) from its
    last checkpoint, in its folder, on its device and ranks; None where it wrote no checkpoint."""
    with open_run(path) as f:
        prm = f["parameters"].attrs
        if not prm.get("checkpoint"):
            return None
        scenario = str(prm.get("scenario", "SCENARIO"))
        sets = "".join(f" --set {shlex.quote(f'{k}={v}')}"
                       for k, v in changed_parameters(scenario, json.loads(prm["json"])).items())
        where = (f" --device {prm['device']}" if "device" in prm else "") + (
            f" --ranks {int(prm['ranks'])} --split-axis {prm['split_axis']}" if "ranks" in prm else "")
        return (f"warpsph run {scenario}{sets} --restart {shlex.quote(str(prm['checkpoint']))} --out "
                f"{shlex.quote(os.path.dirname(os.path.abspath(path)))}{where}")


def describe(path: str) -> str:
    """A few lines on the run in ``path`` (an ``.h5`` or ``.h5.part`` file)."""
    with open_run(path) as f:
        prm = f["parameters"].attrs
        g = f["particles/all"]
        times = read(g["position/time"])
        status = str(prm.get("status", "unknown"))
        lines = [
            f"file:       {os.path.abspath(path)}",
            f"scenario:   {prm.get('scenario', '?')}  (warpsph {prm.get('version', '?')}, "
            f"H5MD {'.'.join(map(str, f['h5md'].attrs['version']))})",
            f"device:     {prm.get('device', '?')} {prm.get('device_name', '')}".rstrip(),
            f"particles:  {g['position/value'].shape[1]} in {int(g['box'].attrs['dimension'])}D",
            f"frames:     {len(times)}, t = {times[0]:.6g} to {times[-1]:.6g} s" if len(times) else "frames:     none",
            f"status:     {STATUS.get(status, status)}",
        ]
        if status == "unstable":
            lines.append(f"            {prm.get('error', '')}")
        if status != "complete":
            command = continue_command(path)
            lines.append(f"continue:   {command} (checkpoint at step {int(prm.get('checkpoint_step', 0))})" if command
                         else "continue:   no checkpoint was written")
        if "wall_time" in prm:
            lines.append(f"wall time:  {float(prm['wall_time']):.2f} s")
        lines.append("parameters: " + json.dumps(json.loads(prm["json"]), sort_keys=True))
        if "results" in f and len(f["results"]):
            lines.append("results:")
            for key in sorted(f["results"]):
                value = read(f["results"][key], ())
                text = np.array2string(np.asarray(value), precision=5) if np.ndim(value) else str(value)
                lines.append(f"  {key}: {text}")
        for check in json.loads(prm.get("checks", "[]")):
            lines.append(Check(check["quantity"], check["value"], check["bound"], check["reference"]).line())
    return "\n".join(lines)
