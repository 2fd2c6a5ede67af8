"""The Kirkwood-Buff surface tension of the thermal slab against the prescribed sigma: in 3D with
both shapes at kB T / (n eps) = 0.01, with the normal pressure across the interfaces, and in 2D
against the pair force's range h_int / dx."""

import numpy as np

from warpsph.scenarios.multiphase import FLAT_BOUND
from warpsph.studies.interfaces import thermal_slab_overrides
from warpsph.studies.registry import register, run_case

KB_BOUND = 0.05  # |sigma_KB / sigma - 1| in 3D at kB T / (n eps) <= 0.01, each shape, finest h_int (issue 44)


def kirkwood_buff_3d(table: dict, device: str, log=print, n_x: int = 14, n_y: int = 36, kT_over_n_eps: float = 0.01,
                     warm_up: int = 3000, frames: int = 200, every: int = 10, resolutions: tuple = (4.5, 6.0)):
    """The 3D slab (n_x x n_y x n_x) at kB T = kT_over_n_eps n eps with each shape at each h_int / dx
    of ``resolutions``: sigma_KB / sigma and the normal pressure P_N(y) in layers one spacing thick,
    over ``frames`` frames ``every`` steps apart after ``warm_up`` steps (the cosine shape's slab
    settles in about 2500). n_x = 14: the periodic width must hold two search radii at h_int = 6 dx.
    The bound applies at the finest h_int."""
    for shape in ("gaussian", "cosine"):
        for h_int in resolutions:
            over = thermal_slab_overrides(3, n_x, n_y, frames, kT_over_n_eps, shape=shape, warm_up=warm_up,
                                          every=every, h_int_over_dx=h_int)
            r = run_case("slab", over, device, log)
            r.update(shape=shape, h_int_over_dx=h_int)
            table.setdefault("runs", []).append(r)
            flat = np.abs(np.subtract(r["normal_pressure"], np.mean(r["normal_pressure"]))) / r["normal_pressure_error"]
            log(f"kirkwood-buff-3d, {shape}, h_int = {h_int:g} dx: sigma_KB / sigma = "
                f"{r['mean_sigma_over_prescribed']:.4f} +- {r['sigma_error']:.4f}, P_N(y) within {flat.max():.2f} "
                f"standard errors; {r['wall_s']:.0f} s")


def chart_kirkwood_buff_3d(tables: list, axes):
    (ax,) = axes
    for table in tables:
        for r in table["runs"]:
            profile, error = np.asarray(r["normal_pressure"]), np.asarray(r["normal_pressure_error"])
            layers = np.arange(len(profile)) + 0.5
            ax.errorbar(layers, profile / profile.mean(), yerr=error / profile.mean(), fmt="o-", ms=3,
                        label=f"{table['device']}, {r['shape']}, h_int = {r['h_int_over_dx']:g} dx: sigma_KB / sigma = "
                              f"{r['mean_sigma_over_prescribed']:.3f}")
            n_y = len(profile)
    for y in (n_y / 4, 3 * n_y / 4):
        ax.axvline(y, color="0.6", ls=":")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set(xlabel="y [spacings] (interfaces dotted)", ylabel="P_N(y) / <P_N>",
           title="3D slab at kB T / (n eps) = 0.01: normal pressure across it")
    ax.legend(fontsize=7)


def summary_kirkwood_buff_3d(table: dict) -> list:
    rows = []
    finest = max(r["h_int_over_dx"] for r in table["runs"])
    for r in table["runs"]:
        what = f"3D slab, {r['shape']} shape, h_int = {r['h_int_over_dx']:g} dx"
        bound = f"{KB_BOUND:.0%}" if r["h_int_over_dx"] == finest else "-"
        rows.append((f"{what}, kB T / (n eps) = {r['kT_over_n_eps']:.3g}: |sigma_KB / sigma - 1|",
                     f"{abs(r['mean_sigma_over_prescribed'] - 1):.4f} (statistical error {r['sigma_error']:.4f})", bound))
        flat = np.abs(np.subtract(r["normal_pressure"], np.mean(r["normal_pressure"]))) / r["normal_pressure_error"]
        rows.append((f"{what}: largest |P_N(y) - <P_N>| / standard error over the {len(flat)} layers, kinetic part "
                     "included", f"{flat.max():.2f}", f"{FLAT_BOUND:g}"))
    return rows


register("kirkwood-buff-3d", kirkwood_buff_3d, chart_kirkwood_buff_3d, 1, summary_kirkwood_buff_3d)


def kirkwood_buff_resolution(table: dict, device: str, log=print, n_x: int = 24, n_y: int = 48,
                             kT_over_n_eps: float = 0.01, resolutions: tuple = (3.0, 4.5, 6.0), warm_up: int = 5000,
                             frames: int = 400, every: int = 10):
    """sigma_KB / sigma of the 2D slab at kB T = kT_over_n_eps n eps with each shape at each h_int / dx
    of ``resolutions``: how the prescription's error (its T_ab integrals for sums over the particles)
    falls as the pair force's range spans more spacings."""
    for shape in ("gaussian", "cosine"):
        for h_int in resolutions:
            over = thermal_slab_overrides(2, n_x, n_y, frames, kT_over_n_eps, shape=shape, warm_up=warm_up,
                                          every=every, h_int_over_dx=h_int)
            r = run_case("slab", over, device, log)
            table.setdefault("runs", []).append({"shape": shape, "h_int_over_dx": h_int, "wall_s": r["wall_s"],
                                                 **{k: r[k] for k in ("mean_sigma_over_prescribed", "sigma_error",
                                                                      "kT_over_n_eps")}})
            log(f"kirkwood-buff-resolution, {shape}, h_int = {h_int:g} dx: sigma_KB / sigma = "
                f"{r['mean_sigma_over_prescribed']:.4f} +- {r['sigma_error']:.4f}; {r['wall_s']:.0f} s")


def chart_kirkwood_buff_resolution(tables: list, axes):
    (ax,) = axes
    for table in tables:
        for shape, marker in (("gaussian", "o"), ("cosine", "s")):
            runs = [r for r in table["runs"] if r["shape"] == shape]
            h = np.array([r["h_int_over_dx"] for r in runs])
            ax.errorbar(h, [r["mean_sigma_over_prescribed"] for r in runs], yerr=[r["sigma_error"] for r in runs],
                        fmt=marker + "-", label=f"{table['device']}, {shape}")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(0.95, 1.05, color="0.9")
    ax.set(xlabel="h_int / dx", ylabel="sigma_KB / sigma",
           title="2D slab at kB T / (n eps) = 0.01: the prescription against the pair force's range")
    ax.legend(fontsize=7)


def summary_kirkwood_buff_resolution(table: dict) -> list:
    rows = []
    for shape in ("gaussian", "cosine"):
        runs = [r for r in table["runs"] if r["shape"] == shape]
        rows.append((f"2D slab, {shape} shape, kB T / (n eps) = {runs[0]['kT_over_n_eps']:.3g}: sigma_KB / sigma at "
                     + ", ".join(f"{r['h_int_over_dx']:g}" for r in runs) + " dx",
                     ", ".join(f"{r['mean_sigma_over_prescribed']:.3f} +- {r['sigma_error']:.3f}" for r in runs), "-"))
    return rows


register("kirkwood-buff-resolution", kirkwood_buff_resolution, chart_kirkwood_buff_resolution, 1,
         summary_kirkwood_buff_resolution)
