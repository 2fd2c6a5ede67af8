"""Validation studies of the channel flows: start-up Poiseuille and Couette against the Morris
series at three resolutions, and the Poiseuille accuracy against speed on each device."""

import tempfile

import h5py
import numpy as np

from warpsph.analytic import couette_startup, poiseuille_startup
from warpsph.measure import convergence_order
from warpsph.params import resolve
from warpsph.run import run
from warpsph.scenarios import get_scenario
from warpsph.studies.registry import register


def channel_convergence(table: dict, device: str, log=print, resolutions=(20, 40, 80), profile_at: int = 40):
    """Poiseuille and Couette (the Morris case): the relative L2 error of v_x against the series at
    each output time at ``resolutions`` particles across, and the profiles at ``profile_at``."""
    for name in ("poiseuille", "couette"):
        sc = get_scenario(name)
        for n in resolutions:
            with tempfile.TemporaryDirectory() as tmp:
                res = run(sc, {"n_across": n}, out_dir=tmp, device=device, quiet=True, log=lambda *_: None)
                if n == profile_at:
                    with h5py.File(res.path) as f:
                        g = f["particles/all"]
                        frames = [k for k, t in enumerate(g["position/time"][:]) if t > 0]
                        fluid = g["species/value"][frames[0]] == 0
                        table[f"{name}_profile"] = {"time": g["position/time"][frames].tolist(),
                                                    "y": g["position/value"][frames[0]][fluid, 1].tolist(),
                                                    "v_x": [g["velocity/value"][k][fluid, 0].tolist() for k in frames]}
            table[f"{name}_{n}"] = {"n_across": n, "time": res.results["time"].tolist(),
                                    "l2_error": res.results["l2_error"].tolist(), "wall_s": res.wall_time}
            log(f"{name} {n} across: L2 error at t = {res.results['time'].tolist()}: "
                + " ".join(f"{e:.2e}" for e in res.results["l2_error"]) + f"  ({res.wall_time:.1f} s)")


def chart_channel_convergence(tables: list, axes):
    table = tables[-1]
    for name, series, ax in (("poiseuille", poiseuille_startup, axes[0]), ("couette", couette_startup, axes[1])):
        p = resolve(get_scenario(name).params, {})
        kw = {"force": p["force"]} if name == "poiseuille" else {"wall_speed": p["wall_speed"]}
        profile = table[f"{name}_profile"]
        yy = np.linspace(0, p["width"], 200)
        for t, v in zip(profile["time"], profile["v_x"]):
            ax.plot(np.asarray(profile["y"]) * 1e3, np.asarray(v) * 1e6, ".", ms=3)
            ax.plot(yy * 1e3, series(yy, t, nu=p["nu"], width=p["width"], **kw) * 1e6, "k-", lw=0.8)
        ax.set(xlabel="y [mm]", ylabel="v_x [um/s]", title=f"{name}: SPH (dots), series (lines)")
    for name, marker in (("poiseuille", "o-"), ("couette", "s--")):
        rows = [r for key, r in table.items() if key.startswith(f"{name}_") and "n_across" in r]
        ns = [r["n_across"] for r in rows]
        for k, t in enumerate(rows[0]["time"]):
            axes[2].loglog(ns, [r["l2_error"][k] for r in rows], marker, label=f"{name} t={t:g} s")
    axes[2].loglog([20, 80], [2e-3, 2e-3 / 16], "k:", label="order 2")
    axes[2].set(xlabel="particles across", ylabel="relative L2 error", title="convergence")
    axes[2].legend(fontsize=7)


def poiseuille_accuracy_speed(table: dict, device: str, log=print):
    """Relative L2 error of start-up Poiseuille flow at t = 0.1125 s against wall-clock time, for
    20, 40, 80 particles across, both kernels, density by summation and by the continuity equation.
    The chart draws every device's file beside each other."""
    rows = []
    table["rows"] = rows
    for kernel, h_over_dx in (("quintic", 1.0), ("wendland_c2", 1.5)):
        for density in ("summation", "continuity"):
            for n in (20, 40, 80):
                with tempfile.TemporaryDirectory() as tmp:
                    res = run(get_scenario("poiseuille"), {"n_across": n, "kernel": kernel, "h_over_dx": h_over_dx,
                                                           "density": density, "t_out": (0.1125,)},
                              out_dir=tmp, device=device, quiet=True, log=lambda *_: None)
                rows.append({"kernel": kernel, "density": density, "n_across": n, "wall_s": res.wall_time,
                             "error": float(res.results["l2_error"][-1]), "steps": res.steps})
                log(f"{kernel}, {density}, {n} across: L2 error {rows[-1]['error']:.2e} in {res.wall_time:.2f} s "
                    f"({res.steps} steps, {device})")


def chart_poiseuille_accuracy_speed(tables: list, axes):
    (ax,) = axes
    for t, marker in zip(tables, "os^v"):
        for k, (kernel, density) in enumerate([(a, b) for a in ("quintic", "wendland_c2")
                                               for b in ("summation", "continuity")]):
            rows = [r for r in t["rows"] if r["kernel"] == kernel and r["density"] == density]
            ax.loglog([r["wall_s"] for r in rows], [r["error"] for r in rows], marker + "-", color=f"C{k}",
                      label=f"{t['device_name']}: {kernel}, {density}")
    ax.set(xlabel="wall-clock time [s]", ylabel="relative L2 error at t = 0.1125 s",
           title="Poiseuille, 20 / 40 / 80 across: accuracy against speed")
    ax.legend(fontsize=7)


def e(values) -> str:
    return ", ".join(f"{v:.2g}" for v in values)


def g(values) -> str:
    return ", ".join(f"{v:g}" for v in values)


def summary_channel_convergence(table: dict) -> list:
    rows = []
    for name in ("poiseuille", "couette"):
        r40 = table[f"{name}_40"]
        rows.append((f"{name} start-up, 40 across: relative L2 error at t = {g(r40['time'])} s", e(r40["l2_error"]),
                     "2e-2, steady 7.5e-3"))
    ns = [n for n in (20, 40, 80) if f"poiseuille_{n}" in table]
    first = [table[f"poiseuille_{n}"]["l2_error"][0] for n in ns]
    order = convergence_order(ns, first)
    rows.append((f"Poiseuille at t = 0.0225 s, {' / '.join(map(str, ns))} across", f"{' / '.join(f'{v:.2g}' for v in first)} "
                 f"(order {order:.2f})", "order 1.6 to 2.6"))
    steady = [table[f"{name}_{n}"]["l2_error"][-1] for name in ("poiseuille", "couette") for n in ns]
    rows.append((f"steady state, {' / '.join(map(str, ns))} across (Poiseuille; Couette)",
                 f"{' / '.join(f'{v:.2g}' for v in steady[:len(ns)])}; {' / '.join(f'{v:.2g}' for v in steady[len(ns):])}",
                 "float32 floor ~1e-4"))
    return rows


def summary_poiseuille_accuracy_speed(table: dict) -> list:
    rows = table["rows"]
    best = {k: min((r for r in rows if r["kernel"] == k and r["n_across"] == 80), key=lambda r: r["error"])
            for k in ("quintic", "wendland_c2")}
    return [(f"Poiseuille at t = 0.1125 s, 80 across, fastest of each kernel: quintic (h = dx), Wendland C2 (h = 1.5 dx)",
             "; ".join(f"{k}: {r['error']:.2g} in {r['wall_s']:.3g} s ({r['density']})" for k, r in best.items()),
             "chart: accuracy against time")]


register("channel-convergence", channel_convergence, chart_channel_convergence, 3, summary_channel_convergence)
register("poiseuille-accuracy-speed", poiseuille_accuracy_speed, chart_poiseuille_accuracy_speed, 1,
         summary_poiseuille_accuracy_speed)
