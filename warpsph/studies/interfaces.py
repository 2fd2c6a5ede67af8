"""Validation studies of thermal noise at PF-SPH interfaces: the temperature beside the slab's two
interfaces, layer by layer on both sides, in 2D and 3D."""

import numpy as np

from warpsph.params import resolve
from warpsph.scenarios import get_scenario
from warpsph.studies.registry import register, run_case

WARM_UP = 1000  # steps before the first frame: the slab starts at rest and the random stress heats it


def thermal_slab_overrides(dim: int, n_x: int, n_y: int, frames: int, thermal_speed: float = 0.1,
                           seed: int = 3) -> dict:
    """The slab's overrides for kB T at ``thermal_speed`` times the capillary speed (the scene's v_max)
    and ``frames`` frames 5 steps apart after WARM_UP steps."""
    slab = get_scenario("slab")
    over = {"dim": dim, "n_x": n_x, "n_y": n_y, "seed": seed}
    fluid = slab.setup(resolve(slab.params, over)).model.fluid
    over["kT"] = fluid.rho0 * fluid.dx ** dim * (thermal_speed * fluid.v_max) ** 2
    dt = min(slab.setup(resolve(slab.params, over)).model.dt_limits().values())
    over["t_out"] = ",".join(f"{(WARM_UP + 5 * k) * dt:.9g}" for k in range(1, frames + 1))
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
