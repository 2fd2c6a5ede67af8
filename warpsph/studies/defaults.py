"""Every scenario's default run and its check: the verdicts of the README's scenario table.

    warpsph validate defaults [--set scenarios=poiseuille,couette]

Each scenario runs with no parameter changed, as ``warpsph run NAME`` does, and its Checks (the
measured quantity, the reference, the bound, PASS or FAIL) are kept with its wall time.
"""

import numpy as np

from warpsph.scenarios import SCENARIOS
from warpsph.studies.registry import register, run_case


def defaults(table: dict, device: str, log=print, scenarios: str = ""):
    """The default run of each scenario (``scenarios``: comma-separated names; empty: all)."""
    names = [s for s in scenarios.split(",") if s] or sorted(SCENARIOS)
    unknown = sorted(set(names) - set(SCENARIOS))
    if unknown:
        raise ValueError(f"--set scenarios: unknown {', '.join(unknown)}; available: {', '.join(sorted(SCENARIOS))}")
    rows = table.setdefault("scenarios", {})
    for name in names:
        out = run_case(name, {}, device, log)
        rows[name] = {"checks": out["checks"], "wall_s": out["wall_s"], "commit": out["commit"]}
        for check in out["checks"]:
            log(f"{name}: {check['quantity']}: {check['value']:.3g} (bound {check['bound']:.3g}) "
                + ("PASS" if check["passed"] else "FAIL"))


def chart_defaults(tables: list, axes):
    """Each default check's value over its bound (below 1 passes), per scenario."""
    (ax,) = axes
    for table in tables:
        names = sorted(table["scenarios"])
        worst = [max((c["value"] / c["bound"] if c["bound"] else np.inf) for c in table["scenarios"][n]["checks"])
                 if table["scenarios"][n]["checks"] else np.nan for n in names]
        ax.barh(names, worst, alpha=0.6, label=f"{table['device_name']}, {table['commit']}")
    ax.axvline(1.0, color="r", lw=1)
    ax.set(xlabel="measured / bound (the worst check of the scenario; < 1 passes)", xscale="log",
           title="every scenario's default run against its reference")
    ax.legend()


def summary(table: dict) -> list:
    """(scenario, its checks, PASS or FAIL) of each default run."""
    rows = []
    for name, row in sorted(table["scenarios"].items()):
        checks = row["checks"]
        measured = "; ".join(f"{c['quantity']}: {c['value']:.3g}" for c in checks) or "no check"
        bound = "; ".join(f"{c['bound']:.3g}" for c in checks)
        verdict = "PASS" if checks and all(c["passed"] for c in checks) else "FAIL"
        rows.append((f"`{name}` default, {row['wall_s']:.0f} s", measured, bound, verdict))
    return rows


register("defaults", defaults, chart_defaults, summary=summary)
