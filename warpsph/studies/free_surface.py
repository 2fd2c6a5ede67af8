"""The tension factor of a free PF-SPH surface: the flat free slab's Kirkwood-Buff tension over the
pairs' own energy T_aa (``free_slab`` at tension_factor = 1, kB T = 0), for each shape and two
thicknesses, against the scene's default factor."""

from warpsph.scenarios.free_surface import TENSION_FACTOR
from warpsph.studies.registry import register, run_case

FACTOR_BOUND = 0.02  # the settled gaussian slab's sigma_KB / T_aa against TENSION_FACTOR

SLABS = (("gaussian", 24), ("gaussian", 48), ("cosine", 24))  # (shape, particles across the slab)


def free_surface_tension(table: dict, device: str, log=print, frames: int = 50, interval: float = 4e-3):
    """sigma_KB / T_aa of each slab of SLABS over ``frames`` frames ``interval`` s apart, the second
    half averaged (the tension settles over about 100 ms)."""
    t_out = ",".join(f"{(k + 1) * interval:.6g}" for k in range(frames))
    for shape, thickness in SLABS:
        r = run_case("free_slab", {"shape": shape, "n_y": thickness, "tension_factor": 1.0, "t_out": t_out}, device,
                     log)
        r.update(shape=shape, thickness=thickness)
        table.setdefault("runs", []).append(r)
        log(f"free-surface-tension, {shape}, {thickness} thick: sigma_KB / T_aa = {r['mean_sigma_over_prescribed']:.4f}"
            f" +- {r['sigma_error']:.4f}; {r['wall_s']:.0f} s")


def chart_free_surface_tension(tables: list, axes):
    (ax,) = axes
    for table in tables:
        for k, r in enumerate(table["runs"]):
            label = f"{table['device']}, {r['shape']}, {r['thickness']} thick"
            ax.plot(r["time"], r["sigma_over_prescribed"], "o-", ms=3, color=f"C{k}", label=label)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set(xlabel="t [s]", ylabel="sigma_KB / T_aa", ylim=(0, 2.5),
           title="free slab, kB T = 0: Kirkwood-Buff tension over the pairs' energy T_aa")
    ax.legend(fontsize=7)


def summary_free_surface_tension(table: dict) -> list:
    rows = []
    for r in table["runs"]:
        rows.append((f"free slab (2D, {r['shape']} shape, h_int = 4.5 dx, {r['thickness']} spacings thick, kB T = 0): "
                     f"tension factor sigma_KB / T_aa, t = {r['time'][0]:g} ... {r['time'][-1]:g} s",
                     f"{r['mean_sigma_over_prescribed']:.3f} +- {r['sigma_error']:.4f}",
                     f"{TENSION_FACTOR:g} within {FACTOR_BOUND:.0%} (the scene's default)" if r["shape"] == "gaussian"
                     else "-"))
        rows.append((f"free slab ({r['shape']}, {r['thickness']} thick): normal pressure / |p_int|; bulk n / n0 - 1; "
                     "outermost row's n / n0", f"{r['normal_pressure'] / r['cohesion']:.2g} +- "
                     f"{r['normal_pressure_error'] / r['cohesion']:.2g}; {r['bulk_n_over_n0'] - 1:.4f}; "
                     f"{r['surface_n_over_n0']:.4f}", "0 within 3 standard errors; -; -"))
    return rows


register("free-surface-tension", free_surface_tension, chart_free_surface_tension, 1, summary_free_surface_tension)
