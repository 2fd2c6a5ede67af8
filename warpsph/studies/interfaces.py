"""Validation studies of thermal noise at PF-SPH interfaces: the temperature beside the slab's two
interfaces, layer by layer on both sides, in 2D and 3D; the surface tension against kB T / (n eps)
with both shapes, and the fit of Lei et al.'s form (the Kirkwood-Buff tension at one kB T:
warpsph.studies.kirkwood_buff)."""

import math

import numpy as np

from warpsph.params import resolve
from warpsph.scenarios import get_scenario
from warpsph.scenarios.multiphase import pair_energy
from warpsph.studies.registry import register, run_case

WARM_UP = 1000  # steps before the first frame: the slab starts at rest and the random stress heats it


def thermal_slab_overrides(dim: int, n_x: int, n_y: int, frames: int, kT_over_n_eps: float = 0.005, seed: int = 3,
                           shape: str = "gaussian", warm_up: int = WARM_UP, every: int = 5,
                           h_int_over_dx: float | None = None) -> dict:
    """The slab's overrides for kB T = ``kT_over_n_eps`` n eps (0.005: a thermal speed of 0.1 the
    capillary speed) and ``frames`` frames ``every`` steps apart after ``warm_up`` steps; with
    ``h_int_over_dx`` beyond the kernel's support (3 h), h grows to h_int / 3 (the neighbour search's
    radius)."""
    slab = get_scenario("slab")
    over = {"dim": dim, "n_x": n_x, "n_y": n_y, "seed": seed, "shape": shape}
    if h_int_over_dx is not None:
        over["h_int_over_dx"] = h_int_over_dx
        if h_int_over_dx > 3 * slab.params["h_over_dx"].default:
            over["h_over_dx"] = h_int_over_dx / 3
    over["kT"] = kT_over_n_eps * pair_energy(resolve(slab.params, over))
    dt = min(slab.setup(resolve(slab.params, over)).model.dt_limits().values())
    over["t_out"] = ",".join(f"{(warm_up + every * k) * dt:.9g}" for k in range(1, frames + 1))
    return over


def interface_temperature(table: dict, device: str, log=print, frames_2d: int = 300, frames_3d: int = 200):
    """m <v_a^2> / kB T in the four layers on each side of the slab's interfaces and in the bulk, at a
    thermal speed of 0.1 the capillary speed: 2D at 24 x 48, 3D at 10 x 24 x 10."""
    for name, (dim, n_x, n_y, frames) in {"2d": (2, 24, 48, frames_2d), "3d": (3, 10, 24, frames_3d)}.items():
        r = table.setdefault("runs", {})[name] = run_case("slab", thermal_slab_overrides(dim, n_x, n_y, frames), device,
                                                          log)
        log(f"interface temperature, {name}: {np.min(r['a_temperature']):.3f} ... {np.max(r['b_temperature']):.3f}; "
            f"{r['wall_s']:.0f} s")


def chart_interface_temperature(tables: list, axes):
    (ax,) = axes
    for table in tables:
        for name, r in table["runs"].items():
            for side, sign in (("a", -1), ("b", 1)):
                t, e = np.asarray(r[f"{side}_temperature"]), np.asarray(r[f"{side}_error"])
                layers = sign * (np.arange(len(t)) + 0.5)
                ax.errorbar(layers, t.mean(axis=1), yerr=e.max(axis=1), fmt="o-" if name == "2d" else "s--",
                            label=f"{table['device']}, {name}, fluid {side}")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(0.97, 1.03, color="0.9")
    ax.set(xlabel="layer beside the interface [spacings] (fluid a < 0 < fluid b)", ylabel="m <v^2> / kB T",
           title="slab at kB T: the temperature beside its interfaces")
    ax.legend(fontsize=7)


def summary_interface_temperature(table: dict) -> list:
    rows = []
    for name, r in table["runs"].items():
        values = np.concatenate([np.ravel(r[k]) for k in ("a_temperature", "b_temperature", "bulk_temperature")])
        error = max(float(np.max(r[k])) for k in ("a_error", "b_error", "bulk_error"))
        rows.append((f"slab at kB T, {name}: m <v_a^2> / kB T in the 4 layers on each side of the interfaces and the "
                     "bulk, each component", f"{values.min():.3f} to {values.max():.3f} (statistical error up to "
                     f"{error:.3f})", "3%"))
    return rows


register("interface-temperature", interface_temperature, chart_interface_temperature, 1, summary_interface_temperature)

def fit_lei(x, sigma, error) -> dict:
    """Weighted least squares of sigma(x) = sigma0 (1 - b x^2)^2 (Lei et al.; x = kB T / (n eps)):
    linear in x^2 for sigma^(1/2) = A + B x^2 (A = sigma0^(1/2), B = -b A), with the errors of
    sigma^(1/2); sigma0 and b with their standard errors, chi^2 per degree of freedom."""
    x, sigma, error = (np.asarray(a, dtype=np.float64) for a in (x, sigma, error))
    root, root_error = np.sqrt(sigma), error / (2 * np.sqrt(sigma))
    design = np.stack([np.ones_like(x), x**2], axis=1) / root_error[:, None]
    coef, *_ = np.linalg.lstsq(design, root / root_error, rcond=None)
    cov = np.linalg.inv(design.T @ design)
    a, b_coef = coef
    b = -b_coef / a
    grad = np.array([b_coef / a**2, -1 / a])  # d b / d (A, B)
    chi2 = float(np.sum(((root - (a + b_coef * x**2)) / root_error) ** 2))
    return {"sigma0": float(a**2), "sigma0_error": float(2 * a * math.sqrt(cov[0, 0])), "b": float(b),
            "b_error": float(math.sqrt(grad @ cov @ grad)), "chi2_per_dof": chi2 / max(len(x) - 2, 1)}


CHI2_BOUND = 2.0  # chi^2 per degree of freedom of the fit of Lei et al.'s form (issue 44)
FALL = 0.2  # the fit's range ends where sigma has fallen by 20% from the coldest point's (issue 44)
ANNEAL_X = 0.025  # below this kB T / (n eps) the warm-up grows as 1 / x: the lattice anneals more slowly


def fitted(runs: list) -> list:
    """The runs, coldest first, up to the last before sigma has fallen by more than FALL."""
    runs = sorted(runs, key=lambda r: r["kT_over_n_eps"])
    coldest = runs[0]["mean_sigma_over_prescribed"]
    end = next((k for k, r in enumerate(runs) if r["mean_sigma_over_prescribed"] < (1 - FALL) * coldest), len(runs))
    return runs[:end]


def surface_tension_temperature(table: dict, device: str, log=print, dim: int = 2, n_x: int = 24, n_y: int = 48,
                                ratios: tuple = (0.005, 0.025, 0.05, 0.075, 0.1, 0.125, 0.15, 0.175, 0.2),
                                warm_up: int = 2000, frames: int = 600, every: int = 10):
    """sigma_KB / sigma (the kinetic part in the stress) of the slab at kB T = x n eps for each x of
    ``ratios``, with each shape (x = 1/2: the thermal speed at the capillary speed, refused), after
    ``warm_up`` steps (times ANNEAL_X / x below ANNEAL_X), and the fit of sigma0 (1 - b x^2)^2,
    sigma0 and b both fitted, over the temperatures up to a fall of FALL (``fitted``)."""
    for shape in ("gaussian", "cosine"):
        runs = table.setdefault("runs", {}).setdefault(shape, [])
        for x in ratios:
            steps = round(warm_up * max(1.0, ANNEAL_X / x))
            over = thermal_slab_overrides(dim, n_x, n_y, frames, x, shape=shape, warm_up=steps, every=every)
            r = run_case("slab", over, device, log)
            runs.append({k: r[k] for k in ("kT_over_n_eps", "mean_sigma_over_prescribed", "sigma_error", "wall_s",
                                           "commit")})
            log(f"surface-tension-temperature, {shape}, x = {x:g}: sigma / sigma_prescribed = "
                f"{r['mean_sigma_over_prescribed']:.4f} +- {r['sigma_error']:.4f}; {r['wall_s']:.0f} s")
        used = fitted(runs)
        table.setdefault("fits", {})[shape] = {**fit_lei([r["kT_over_n_eps"] for r in used],
                                                         [r["mean_sigma_over_prescribed"] for r in used],
                                                         [r["sigma_error"] for r in used]),
                                               "fitted": len(used)}
        log(f"surface-tension-temperature, {shape}: {table['fits'][shape]}")


def chart_surface_tension_temperature(tables: list, axes):
    (ax,) = axes
    for table in tables:
        for (shape, runs), marker in zip(table["runs"].items(), "os"):
            fit = table["fits"][shape]
            runs = sorted(runs, key=lambda r: r["kT_over_n_eps"])
            used = fit.get("fitted", len(runs))  # a result from before the fit's range: all of them
            for part, face in ((runs[:used], None), (runs[used:], "none")):
                if part:
                    ax.errorbar([r["kT_over_n_eps"] for r in part], [r["mean_sigma_over_prescribed"] for r in part],
                                yerr=[r["sigma_error"] for r in part], fmt=marker, mfc=face,
                                label=f"{table['device']}, {shape}" + (" (beyond the fit)" if face else ""))
            grid = np.linspace(0, runs[used - 1]["kT_over_n_eps"], 100)
            ax.plot(grid, fit["sigma0"] * (1 - fit["b"] * grid**2) ** 2, "-",
                    label=f"{shape}, {table['device']}: b = {fit['b']:.2f} +- {fit['b_error']:.2f}, "
                          f"chi^2/dof {fit['chi2_per_dof']:.2f}")
    ax.set(xlabel="kB T / (n eps)", ylabel="sigma / sigma (prescribed, kB T = 0)",
           title="surface tension against temperature (slab, Kirkwood-Buff)")
    ax.legend(fontsize=7)


def summary_surface_tension_temperature(table: dict) -> list:
    rows = []
    for shape, fit in table["fits"].items():
        x = sorted(r["kT_over_n_eps"] for r in table["runs"][shape])[:fit.get("fitted")]
        span = f" (to a fall of {FALL:.0%})" if "fitted" in fit else ""  # (a result from before the fit's range)
        rows.append((f"sigma(kB T), {shape} shape, {len(x)} temperatures kB T / (n eps) = {min(x):g} ... {max(x):g}"
                     f"{span}: chi^2 per degree of freedom of sigma0 (1 - b x^2)^2 (b = {fit['b']:.3f} +- "
                     f"{fit['b_error']:.3f}, sigma0 / sigma = {fit['sigma0']:.4f} +- {fit['sigma0_error']:.4f})",
                     f"{fit['chi2_per_dof']:.2f}", f"{CHI2_BOUND:g}"))
    return rows


register("surface-tension-temperature", surface_tension_temperature, chart_surface_tension_temperature, 1,
         summary_surface_tension_temperature)
