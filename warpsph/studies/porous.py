"""Validation studies of solids: Stokes flow through arrays of cylinders and spheres against
Sangani and Acrivos (1982) and Zick and Homsy (1982), the image route, Galilean invariance with
moving bodies, Darcy flow through a random pack of discs, and the temperature next to walls."""

import importlib.util
import math
import os
from functools import partial

import h5py
import numpy as np

from warpsph.measure import convergence_order
from warpsph.scenarios import get_scenario
from warpsph.studies.registry import register, run_case

CYLINDERS_T_END = 6000.0  # [s]: U steady to < 1e-3 over the last tenth at 80 per diameter
# the cylinders' Mach number: at 0.1 (the porous flows' default) U drifts by 0.69% and 0.37% over the
# last tenth at 20 and 40 per diameter (this study at 2e8583a: the density, and with it the particles'
# arrangement, varies by ~Ma^2); at 0.05 it is steady to the rule, for no more steps (dt is the
# viscous limit's)
CYLINDERS_MACH = 0.05


def finished(table: dict, key: str) -> list:
    """The resolutions of ``table[key]`` that finished (a stopped study keeps the rows it finished)."""
    return [n for n in table["resolutions"] if str(n) in table.get(key, {})]


def cylinder_array(table: dict, device: str, log=print, resolutions: tuple | None = None,
                   fractions: tuple | None = None, image: bool | None = None,
                   t_end: float = CYLINDERS_T_END, mach: float = CYLINDERS_MACH, movie: str = ""):
    """The square array of cylinders (c = 0.1257, Re ~ 0.17): K at ``resolutions`` particles per
    diameter against Sangani and Acrivos, with the drag on the body; with ``image``, the image
    route (4 pixels per dx) at each resolution up to 40; everything moving at V = 2 U along y
    (Galilean invariance) at the coarsest; and K at the solid ``fractions`` (default 0.05, 0.2) at 20
    per diameter, with both definitions of the drag (module docstring of warpsph.scenarios.porous);
    every run at Mach number ``mach`` (CYLINDERS_MACH).
    The image route runs where scipy is (its distance transform). ``movie``: keep the finest run's
    file there for a movie. Defaults: 20, 40 and 80 per diameter on a GPU, 20 and 40 on a CPU (80
    takes hours there: ``--set resolutions=20,40,80 --work runs`` lets it span sessions)."""
    gpu = device.startswith("cuda")
    resolutions = tuple(resolutions or ((20, 40, 80) if gpu else (20, 40)))
    fractions = tuple(fractions if fractions is not None else (0.05, 0.2))
    image = importlib.util.find_spec("scipy") is not None if image is None else image
    table.update(resolutions=list(resolutions), image_route=image, t_end=t_end, mach=mach)
    base = {"t_end": t_end, "mach": mach}
    for n in resolutions:
        keep = movie if movie and n == resolutions[-1] else None
        r = table.setdefault("analytic", {})[str(n)] = run_case("cylinder_array", {**base, "n_diameter": n},
                                                                  device, log, keep)
        log(f"cylinders, {n} per diameter: K = {r['K']:.3f} (Sangani-Acrivos {r['K_reference']:.2f}, "
            f"{r['K'] / r['K_reference'] - 1:+.2%}); U changed {r['U_change_last_tenth']:+.1e} over the last tenth; "
            f"drag / rho F V = {r['drag_over_rho_F_V']:.4f}; {r['steps']} steps in {r['wall_s']:.0f} s")
    for n in [n for n in resolutions if n <= 40 and image]:
        r = table.setdefault("image", {})[str(n)] = run_case("cylinder_array", {**base, "n_diameter": n,
                                                                                 "route": "image"}, device, log)
        log(f"cylinders from an image, {n} per diameter: K = {r['K']:.3f}, "
            f"{r['K'] / table['analytic'][str(n)]['K'] - 1:+.2%} from the analytic route")
    n = resolutions[0]
    fixed = table["analytic"][str(n)]
    r = table["galilean"] = run_case("cylinder_array", {**base, "n_diameter": n, "speed": 2 * fixed["U"]},
                                     device, log)
    log(f"cylinders moving at V = 2 U along y, {n} per diameter: drag {r['drag_over_rho_F_V'] / fixed['drag_over_rho_F_V'] - 1:+.2%}, "
        f"U relative to the cylinders {r['U'] / fixed['U'] - 1:+.2%} from the fixed array")
    for c in fractions:
        radius = float(np.sqrt(c * 0.01 / np.pi))
        r = table.setdefault("fractions", {})[str(c)] = run_case("cylinder_array", {**base, "n_diameter": 20,
                                                                                     "radius": radius}, device, log)
        log(f"cylinders at c = {c}: K = {r['K']:.3f} (Sangani-Acrivos {r['K_reference']:.2f}); with the force on the "
            f"body alone, (1 - c) K = {(1 - c) * r['K']:.3f}")


def chart_cylinder_array(tables: list, axes):
    ax, ax2 = axes
    for t, marker in zip(tables, "os^"):
        ns = [int(n) for n in t["analytic"]]
        ref = t["analytic"][str(ns[0])]["K_reference"]
        ax.semilogx(ns, [t["analytic"][str(n)]["K"] for n in ns], marker + "-", label=f"{t['device_name']}: analytic")
        if "image" in t:
            ni = [int(n) for n in t["image"]]
            ax.semilogx(ni, [t["image"][str(n)]["K"] for n in ni], marker + "--", mfc="none", label="image route")
        if "galilean" in t:
            ax.semilogx([ns[0]], [t["galilean"]["K"]], "k" + marker, mfc="none", ms=10, label="moving at V = 2 U")
    ax.axhline(ref, color="k", lw=0.8, label=f"Sangani-Acrivos {ref:.2f}")
    ax.axhspan(0.98 * ref, 1.02 * ref, color="k", alpha=0.08, label="2%")
    ax.set(xlabel="particles per diameter", ylabel="K = F L^2 / (nu U)", title="square array of cylinders, c = 0.1257")
    ax.legend(fontsize=7)
    t = tables[-1]
    if t.get("fractions"):
        rows = [(0.1257, t["analytic"][str(t["resolutions"][0])])] + [(float(c), r) for c, r in t["fractions"].items()]
        rows.sort(key=lambda cr: cr[0])
        c = np.array([cr[0] for cr in rows])
        k = np.array([cr[1]["K"] for cr in rows])
        ref = np.array([cr[1]["K_reference"] for cr in rows])
        ax2.plot(c, k / ref, "o-", label="K with rho F L^2 (the references' force)")
        ax2.plot(c, (1 - c) * k / ref, "s--", label="with rho F (L^2 - pi a^2), the force on the body")
        ax2.axhline(1.0, color="k", lw=0.8)
        ax2.set(xlabel="solid fraction c", ylabel="K / Sangani-Acrivos", title="20 per diameter: which force K takes")
        ax2.legend(fontsize=7)


def summary_cylinder_array(table: dict) -> list:
    ns = finished(table, "analytic")
    a = table["analytic"]
    errors = [abs(a[str(n)]["K"] / a[str(n)]["K_reference"] - 1) for n in ns]
    rows = [(f"square array of cylinders, c = 0.1257: K at {' / '.join(map(str, ns))} per diameter (Sangani-Acrivos "
             f"{a[str(ns[0])]['K_reference']:.2f})", " / ".join(f"{a[str(n)]['K']:.2f}" for n in ns)
             + f" (errors {' / '.join(f'{e:.1%}' for e in errors)}"
             + (f"; order {convergence_order(ns, errors):.2f}" if len(ns) > 1 else "") + ")", "2% at 80 per diameter"),
            ("... the drag on the body / rho F (L^2 - pi a^2); U's change over the last tenth of the run",
             " / ".join(f"{a[str(n)]['drag_over_rho_F_V']:.4f}" for n in ns) + "; "
             + " / ".join(f"{a[str(n)]['U_change_last_tenth']:.1e}" for n in ns), "1%; 1e-3")]
    if "image" in table:
        rows.append(("... from an image (4 pixels per dx): K / K of the analytic route, "
                     + " / ".join(table["image"]) + " per diameter",
                     " / ".join(f"{table['image'][n]['K'] / a[n]['K']:.4f}" for n in table["image"]), "1%"))
    if "galilean" in table:
        g, f = table["galilean"], a[str(ns[0])]
        rows.append((f"... all moving at V = 2 U along y, {ns[0]} per diameter: drag, U relative to the cylinders / fixed",
                     f"{g['drag_over_rho_F_V'] / f['drag_over_rho_F_V']:.4f}, {g['U'] / f['U']:.4f}", "1%"))
    return rows


def sphere_array(table: dict, device: str, log=print, resolutions: tuple | None = None, t_end: float = 5000.0):
    """The simple cubic array of spheres at solid fraction 0.125 against Zick and Homsy, at
    ``resolutions`` particles per diameter (default 16 and 20; 20 and 40 on a GPU)."""
    resolutions = tuple(resolutions or ((20, 40) if device.startswith("cuda") else (16, 20)))
    table.update(resolutions=list(resolutions), t_end=t_end)
    for n in resolutions:
        r = table.setdefault("analytic", {})[str(n)] = run_case("sphere_array", {"n_diameter": n, "t_end": t_end},
                                                                  device, log)
        log(f"spheres, {n} per diameter: K = {r['K']:.3f} (Zick-Homsy {r['K_reference']:.3f}, "
            f"{r['K'] / r['K_reference'] - 1:+.2%}); U changed {r['U_change_last_tenth']:+.1e} over the last tenth; "
            f"drag / rho F V = {r['drag_over_rho_F_V']:.4f}; {r['steps']} steps in {r['wall_s']:.0f} s")


def chart_sphere_array(tables: list, axes):
    (ax,) = axes
    for t, marker in zip(tables, "os^"):
        ns = [int(n) for n in t["analytic"]]
        ax.semilogx(ns, [t["analytic"][str(n)]["K"] for n in ns], marker + "-", label=t["device_name"])
        ref = t["analytic"][str(ns[0])]["K_reference"]
    ax.axhline(ref, color="k", lw=0.8, label=f"Zick-Homsy {ref:.3f}")
    ax.axhspan(0.97 * ref, 1.03 * ref, color="k", alpha=0.08, label="3%")
    ax.set(xlabel="particles per diameter", ylabel="K = F L^3 / (6 pi nu a U)",
           title="simple cubic array of spheres, c = 0.125")
    ax.legend(fontsize=7)


def summary_sphere_array(table: dict) -> list:
    a = table["analytic"]
    ns = finished(table, "analytic")
    errors = [a[str(n)]["K"] / a[str(n)]["K_reference"] - 1 for n in ns]
    return [(f"simple cubic array of spheres, c = 0.125: K at {' / '.join(map(str, ns))} per diameter (Zick-Homsy "
             f"{a[str(ns[0])]['K_reference']:.3f})", " / ".join(f"{a[str(n)]['K']:.3f}" for n in ns)
             + f" (errors {' / '.join(f'{e:+.1%}' for e in errors)})", "3%")]


def disc_pack(table: dict, device: str, log=print, resolutions=(10, 14), t_end: float = 3.0, field: str = ""):
    """A random pack of 50 polydisperse discs (porosity about 0.5, throats at least 0.3 R wide):
    the permeability k = nu U / F at ``resolutions`` particles per mean radius, and at F / 2 at the
    coarsest (Darcy: the same k), in the same fluid: its sound speed sqrt(F L) / mach kept by mach /
    sqrt(2) (the pressure forces of the lattice's own relaxation, at U ~ 1e-9 m/s comparable to the
    drive, are then those of the run at F). ``field``: keep the finest run's file there (the chart
    draws its speed field)."""
    table.update(resolutions=list(resolutions), t_end=t_end)
    for n in resolutions:
        keep = field if field and n == resolutions[-1] else None
        r = table.setdefault("runs", {})[str(n)] = run_case("disc_pack", {"n_radius": n, "t_end": t_end}, device, log,
                                                              keep)
        log(f"disc pack, {n} per radius: k = {r['permeability']:.4e} m^2; U changed {r['U_change_last_tenth']:+.1e} "
            f"over the last tenth; drag / rho F V = {r['drag_over_rho_F_V']:.4f}; {r['wall_s']:.0f} s")
    n = resolutions[0]
    params = get_scenario("disc_pack").params
    r = table["half_force"] = run_case("disc_pack", {"n_radius": n, "t_end": t_end, "force": params["force"].default / 2,
                                                     "mach": params["mach"].default / math.sqrt(2)}, device, log)
    log(f"disc pack at F / 2: k = {r['permeability']:.4e} m^2, {r['permeability'] / table['runs'][str(n)]['permeability'] - 1:+.2%}")
    if field and os.path.exists(field):
        with h5py.File(field) as f:
            g = f["particles/all"]
            table["field"] = {"x": g["position/value"][-1][:, :2].tolist(),
                              "speed": np.linalg.norm(g["velocity/value"][-1], axis=1).tolist(),
                              "body": g["body/value"][-1].tolist()}


def chart_disc_pack(tables: list, axes):
    ax, ax2 = axes
    t = tables[-1]
    if "field" in t:
        x, speed, body = (np.asarray(t["field"][k]) for k in ("x", "speed", "body"))
        fluid = body < 0
        sc = ax.scatter(x[fluid, 0] * 1e3, x[fluid, 1] * 1e3, c=speed[fluid] * 1e6, s=1, cmap="viridis")
        ax.scatter(x[~fluid, 0] * 1e3, x[~fluid, 1] * 1e3, c="0.3", s=1)
        ax.figure.colorbar(sc, ax=ax, label="speed [um/s]")
        ax.set(aspect="equal", xlabel="x [mm]", ylabel="y [mm]", title="random pack of 50 discs: speed")
    ns = [int(n) for n in t["runs"]]
    ax2.plot(ns, [t["runs"][str(n)]["permeability"] for n in ns], "o-", label="F")
    ax2.plot([ns[0]], [t["half_force"]["permeability"]], "s", mfc="none", ms=10, label="F / 2")
    ax2.set(xlabel="particles per mean radius", ylabel="permeability k [m^2]", title="Darcy permeability")
    ax2.legend(fontsize=7)


def summary_disc_pack(table: dict) -> list:
    runs = table["runs"]
    ns = finished(table, "runs")
    return [(f"random pack of 50 discs: permeability at {' / '.join(map(str, ns))} particles per mean radius",
             " / ".join(f"{runs[str(n)]['permeability']:.3e} m^2" for n in ns), "study"),
            (f"... at F / 2 / at F ({ns[0]} per radius): Darcy",
             f"{table['half_force']['permeability'] / runs[str(ns[0])]['permeability']:.4f}", "1%")]


def thermal_walls(table: dict, device: str, log=print, slip_ratio: float = 0.0):
    """The kinetic temperature next to walls at kB T: the channel at rest in 2D and 3D (first
    three layers of each wall, and the bulk) and around the cylinders of the array; with
    ``slip_ratio``, Navier walls of slip length ``slip_ratio`` times the channel's width and the
    cylinders' radius."""
    width = get_scenario("thermal_channel").params["width"].default
    radius = get_scenario("cylinder_array").params["radius"].default
    walls = {"slip_length": slip_ratio * width}
    cases = {"channel_2d": ("thermal_channel", dict(walls)),
             "channel_3d": ("thermal_channel", {"dim": 3, "n_across": 10, "n_along": 8, "frames": 400, **walls}),
             "cylinders": ("cylinder_array", {"force": 0.0, "kT": 4.11e-21, "transport": 0.0, "t_end": 1500.0,
                                              "frames": 600, "mach": 0.1, "slip_length": slip_ratio * radius})}
    for name, (scenario, overrides) in cases.items():
        r = table[name] = run_case(scenario, overrides, device, log)
        values = {k: np.asarray(v) for k, v in r.items() if k.endswith("temperature")}
        log(f"{name}: T / kT from {min(v.min() for v in values.values()):.3f} to "
            f"{max(v.max() for v in values.values()):.3f}")


def chart_thermal_walls(tables: list, axes):
    (ax,) = axes
    t = tables[-1]
    labels, values, errors = [], [], []
    for name in ("channel_2d", "channel_3d"):
        for wall in ("bottom", "top"):
            for k, (row, err) in enumerate(zip(t[name][f"{wall}_temperature"], t[name][f"{wall}_error"])):
                labels.append(f"{name} {wall} {k + 1}")
                values.append(np.mean(row))
                errors.append(np.sqrt(np.mean(np.square(err))) / np.sqrt(len(err)))
        labels.append(f"{name} bulk")
        values.append(np.mean(t[name]["bulk_temperature"]))
        errors.append(np.sqrt(np.mean(np.square(t[name]["bulk_error"]))))
    for k, (row, err) in enumerate(zip(t["cylinders"]["layer_temperature"], t["cylinders"]["layer_error"])):
        labels.append(f"cylinder {'bulk' if k == 3 else k + 1}")
        values.append(np.mean(row))
        errors.append(np.sqrt(np.mean(np.square(err))) / np.sqrt(len(err)))
    ax.errorbar(range(len(values)), values, yerr=errors, fmt="o")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(0.97, 1.03, color="k", alpha=0.08, label="3%")
    ax.set_xticks(range(len(labels)), labels, rotation=90, fontsize=6)
    slip = t["parameters"].get("slip_ratio", 0.0)
    ax.set(ylabel="m <v^2> / kB T (mean of the components)",
           title="temperature next to " + (f"Navier walls, l = {slip:g} H or {slip:g} a" if slip else "no-slip walls")
           + " (layers 1-3, bulk)")


def summary_thermal_walls(table: dict) -> list:
    def span(name, keys):
        v = np.concatenate([np.ravel(table[name][k]) for k in keys])
        return f"{v.min():.3f} to {v.max():.3f}"

    def worst_error(name, keys):
        return max(float(np.max(table[name][k])) for k in keys)

    slip = table["parameters"].get("slip_ratio", 0.0)
    walls = f", Navier walls of l/H = {slip:g}" if slip else ""
    rows = []
    for name, label in (("channel_2d", f"2D channel at rest, 20 across{walls}"),
                        ("channel_3d", f"3D channel at rest, 10 across{walls}")):
        keys = ("bottom_temperature", "top_temperature", "bulk_temperature")
        rows.append((f"kinetic temperature / kB T, {label}: layers 1-3 of each wall and the bulk, each component",
                     span(name, keys) + f" (statistical error up to {worst_error(name, [k.replace('temperature', 'error') for k in keys]):.3f})",
                     "3%"))
    rows.append((f"... around the cylinders of the array (20 per diameter{f', l/a = {slip:g}' if slip else ''}): "
                 "layers 1-3 and beyond",
                 span("cylinders", ("layer_temperature",))
                 + f" (statistical error up to {worst_error('cylinders', ('layer_error',)):.3f})", "3%"))
    return rows


register("cylinder-array", cylinder_array, chart_cylinder_array, 2, summary_cylinder_array)
register("sphere-array", sphere_array, chart_sphere_array, 1, summary_sphere_array)
register("disc-pack", disc_pack, chart_disc_pack, 2, summary_disc_pack)
register("thermal-walls", thermal_walls, chart_thermal_walls, 1, summary_thermal_walls)
register("thermal-slip-walls", partial(thermal_walls, slip_ratio=0.1), chart_thermal_walls, 1, summary_thermal_walls)
