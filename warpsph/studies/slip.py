"""Validation studies of Navier slip walls (warpsph.terms.navier_slip): steady slip Couette and
Poiseuille flow against their profiles at three slip lengths and three resolutions, start-up slip
Poiseuille against its eigen-series, a 3D slip channel against the 2D one, the drag of the square
array of cylinders against the slip length, and the temperature next to slip walls."""

import math
import os
import tempfile
from functools import partial

import h5py
import numpy as np

from warpsph.analytic import kuwabara_slip_drag, robin_roots
from warpsph.measure import convergence_order
from warpsph.params import resolve
from warpsph.scenarios import get_scenario
from warpsph.studies.registry import register, run_case

STEADY_E_FOLDS = 12.0  # a steady run lasts this many decay times of the slowest mode (its part: e^-12 = 6e-6)


def steady_time(width: float, nu: float, slip: float) -> float:
    """STEADY_E_FOLDS / (nu k_1^2) [s], k_1 the first root of k tan(k H / 2) = 1 / l: the slowest
    mode of a channel between Navier walls decays as exp(-nu k_1^2 t)."""
    k = robin_roots(width / 2, slip, 1)[0]
    return STEADY_E_FOLDS / (nu * k * k)


def layer_profile(path: str, dx: float) -> tuple:
    """(y of each lattice row of fluid, mean v_x of the row) at the last frame of an H5MD file; ``dx``
    the lattice spacing [m] (the rows start at (k + 1/2) dx)."""
    with h5py.File(path) as f:
        g = f["particles/all"]
        fluid = g["species/value"][-1] == 0
        y = g["position/value"][-1][fluid, 1]
        v = g["velocity/value"][-1][fluid, 0]
    rows = np.floor(y / dx).astype(int)
    keys = np.unique(rows)
    return (np.array([y[rows == k].mean() for k in keys]), np.array([v[rows == k].mean() for k in keys]))


def slip_channels(table: dict, device: str, log=print, resolutions=(20, 40, 80), ratios=(0.01, 0.1, 1.0),
                  startup_ratio: float = 0.1, startup_at: int = 40, across_3d: int = 20, h_over_dx: float = 1.0,
                  extras: bool = True):
    """The relative L2 error of v_x against the steady slip profiles, Couette u = U (y + l) / (H + 2 l)
    and Poiseuille u = F / (2 nu) (y (H - y) + H l), for l / H in ``ratios`` at ``resolutions``
    particles across, each run lasting steady_time; the start-up Poiseuille error at the default
    output times for l / H = ``startup_ratio`` at ``startup_at`` across; and the steady 3D
    Poiseuille channel at ``across_3d`` across against the series and against the 2D one (the mean
    v_x of each lattice row); the last two only with ``extras``. ``h_over_dx``: the smoothing
    length. At h = dx the steady error stops falling near 1e-3: the rows shear past each other
    and the viscous sum's quadrature error on the sheared lattice, O(1) in dx / h, is left (no
    slip too: 7.9e-5 at t = 1 s, 9.9e-4 at 8 s, 20 across); at h = 1.5 dx it is 15 times smaller,
    at the float32 floor (about 5e-5) at every resolution."""
    for flow in ("poiseuille", "couette"):
        p = resolve(get_scenario(flow).params, {})
        for ratio in ratios:
            slip = ratio * p["width"]
            t_end = steady_time(p["width"], p["nu"], slip)
            for n in resolutions:
                r = run_case(flow, {"n_across": n, "slip_length": slip, "t_out": (t_end,), "h_over_dx": h_over_dx},
                             device, log)
                table.setdefault(flow, {}).setdefault(str(ratio), {})[str(n)] = r
                log(f"{flow}, l / H = {ratio}, {n} across, h = {h_over_dx:g} dx, t = {t_end:.2f} s: L2 error {r['l2_error'][-1]:.2e} "
                    f"({r['wall_s']:.0f} s)")
    if not extras:
        return
    p = resolve(get_scenario("poiseuille").params, {})
    r = table["startup"] = run_case("poiseuille", {"n_across": startup_at, "slip_length": startup_ratio * p["width"]},
                                    device, log)
    log(f"start-up slip Poiseuille, l / H = {startup_ratio}, {startup_at} across: L2 error at t = {r['time']} s: "
        + " ".join(f"{e:.2e}" for e in r["l2_error"]))
    slip = startup_ratio * p["width"]
    t_end = steady_time(p["width"], p["nu"], slip)
    with tempfile.TemporaryDirectory() as tmp:
        profiles = {}
        for dim in (2, 3):
            path = os.path.join(tmp, f"{dim}d.h5")
            r = table[f"channel_{dim}d"] = run_case("poiseuille", {"n_across": across_3d, "slip_length": slip,
                                                                   "t_out": (t_end,), "dim": dim}, device, log, path)
            profiles[dim] = layer_profile(path, p["width"] / across_3d)
    (y2, v2), (y3, v3) = profiles[2], profiles[3]
    table["profile_3d_vs_2d"] = float(np.linalg.norm(v3 - v2) / np.linalg.norm(v2))
    table["profile_2d"] = {"y": y2.tolist(), "v_x": v2.tolist(), "v_x_3d": v3.tolist()}
    log(f"3D slip channel, {across_3d} across, l / H = {startup_ratio}: L2 error {table['channel_3d']['l2_error'][-1]:.2e}"
        f" (2D {table['channel_2d']['l2_error'][-1]:.2e}); 3D rows against 2D rows {table['profile_3d_vs_2d']:.2e}")


def slip_startup_order(table: dict, device: str, log=print, resolutions=(20, 40, 80), ratio: float = 0.1,
                       times=(0.0225, 0.1125, 0.225)):
    """Start-up slip Poiseuille, l / H = ``ratio``, against its eigen-series at ``times`` [s] at
    ``resolutions`` particles across: the transient's error, above the steady floor, gives the order."""
    width = get_scenario("poiseuille").params["width"].default
    for n in resolutions:
        r = table.setdefault("startup", {})[str(n)] = run_case(
            "poiseuille", {"n_across": n, "slip_length": ratio * width, "t_out": tuple(times)}, device, log)
        log(f"start-up slip Poiseuille, l / H = {ratio}, {n} across: " + " ".join(f"{e:.2e}" for e in r["l2_error"]))


def summary_slip_startup_order(table: dict) -> list:
    runs = table["startup"]
    ns = [int(n) for n in runs]
    rows = []
    for k, t in enumerate(runs[str(ns[0])]["time"]):
        errors = [runs[str(n)]["l2_error"][k] for n in ns]
        rows.append((f"start-up slip Poiseuille, l/H = {table['parameters']['ratio']:g}, t = {t:g} s: L2 error at "
                     f"{' / '.join(map(str, ns))} across; order", " / ".join(f"{e:.1e}" for e in errors)
                     + f"; {convergence_order(ns, errors):.2f}", "order 1.6 to 2.6 at the first time"))
    return rows


def chart_slip_startup_order(tables: list, axes):
    (ax,) = axes
    runs = tables[-1]["startup"]
    ns = [int(n) for n in runs]
    for k, t in enumerate(runs[str(ns[0])]["time"]):
        errors = [runs[str(n)]["l2_error"][k] for n in ns]
        ax.loglog(ns, errors, "o-", label=f"t = {t:g} s (order {convergence_order(ns, errors):.2f})")
    ax.loglog([20, 80], [2e-3, 2e-3 / 16], "k:", label="order 2")
    ax.set(xlabel="particles across", ylabel="relative L2 error", title="start-up slip Poiseuille, l/H = 0.1")
    ax.legend(fontsize=7)


def chart_slip_channels(tables: list, axes):
    t = tables[-1]
    ax, ax2 = axes
    for flow, marker in (("poiseuille", "o-"), ("couette", "s--")):
        for ratio, runs in t[flow].items():
            ns = [int(n) for n in runs]
            ax.loglog(ns, [runs[str(n)]["l2_error"][-1] for n in ns], marker, label=f"{flow}, l/H = {ratio}")
    ax.axhline(0.01, color="k", lw=0.8, label="1%")
    ax.set(xlabel="particles across", ylabel="relative L2 error (steady)", title="slip channels")
    ax.legend(fontsize=7)
    prof = t["profile_2d"]
    ax2.plot(np.asarray(prof["y"]) * 1e3, np.asarray(prof["v_x"]) * 1e6, "o", ms=3, label="2D, row means")
    ax2.plot(np.asarray(prof["y"]) * 1e3, np.asarray(prof["v_x_3d"]) * 1e6, "x", ms=4, label="3D, row means")
    p = resolve(get_scenario("poiseuille").params, {})
    slip = float(t["parameters"]["startup_ratio"]) * p["width"]
    y = np.linspace(0, p["width"], 200)
    ax2.plot(y * 1e3, p["force"] / (2 * p["nu"]) * (y * (p["width"] - y) + p["width"] * slip) * 1e6, "k-", lw=0.8,
             label="F/(2 nu) (y (H - y) + H l)")
    ax2.set(xlabel="y [mm]", ylabel="v_x [um/s]", title=f"steady slip Poiseuille, l/H = {t['parameters']['startup_ratio']}")
    ax2.legend(fontsize=7)


def chart_slip_channels_order(tables: list, axes):
    t = tables[-1]
    (ax,) = axes
    for flow, marker in (("poiseuille", "o-"), ("couette", "s--")):
        for ratio, runs in t[flow].items():
            ns = [int(n) for n in runs]
            errors = [runs[str(n)]["l2_error"][-1] for n in ns]
            ax.loglog(ns, errors, marker, label=f"{flow}, l/H = {ratio} (order {convergence_order(ns, errors):.2f})")
    ax.loglog([20, 80], [1e-4, 1e-4 / 16], "k:", label="order 2")
    ax.set(xlabel="particles across", ylabel="relative L2 error (steady)",
           title=f"slip channels, h = {t['parameters']['h_over_dx']:g} dx")
    ax.legend(fontsize=7)


def summary_slip_channels(table: dict) -> list:
    h = table["parameters"].get("h_over_dx", 1.0)
    rows = []
    for flow in ("poiseuille", "couette"):
        for ratio, runs in table[flow].items():
            ns = [int(n) for n in runs]
            errors = [runs[str(n)]["l2_error"][-1] for n in ns]
            rows.append((f"steady slip {flow}, l/H = {ratio}, h = {h:g} dx: L2 error at {' / '.join(map(str, ns))} across"
                         + (f"; order" if len(ns) > 1 else ""),
                         " / ".join(f"{e:.1e}" for e in errors)
                         + (f"; {convergence_order(ns, errors):.2f}" if len(ns) > 1 else ""),
                         "1% at 40"))
    if "startup" in table:
        r = table["startup"]
        rows.append((f"start-up slip Poiseuille, l/H = {table['parameters']['startup_ratio']}, "
                     f"{table['parameters']['startup_at']} across: L2 error at t = {' / '.join(f'{x:g}' for x in r['time'])} s",
                     " / ".join(f"{e:.1e}" for e in r["l2_error"]), "2%"))
    if "profile_3d_vs_2d" in table:
        rows.append((f"3D slip channel, {table['parameters']['across_3d']} across: L2 error; its rows against the 2D rows",
                     f"{table['channel_3d']['l2_error'][-1]:.1e}; {table['profile_3d_vs_2d']:.1e}", "1%"))
    return rows


register("slip-channels", slip_channels, chart_slip_channels, 2, summary_slip_channels)
# the steady error at a smoothing length of 1.5 dx, where the quadrature error of the sheared lattice is small
register("slip-channels-order", partial(slip_channels, ratios=(0.1,), h_over_dx=1.5, extras=False),
         chart_slip_channels_order, 1, summary_slip_channels)


def slip_cylinders(table: dict, device: str, log=print, ratios=(0.0, 0.001, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0),
                   resolutions: tuple | None = None, second=(0.1, 1.0, 10.0), t_end: float = 12000.0, frames: int = 30,
                   free: bool = True):
    """The square array of cylinders of the solids issue (c = 0.1257) with Navier walls: K against
    l / a for l / a in ``ratios`` (0: the no-slip wall) and free slip (l = inf, beta = 0) at the
    first of ``resolutions`` particles per diameter, and at the others for the ratios in ``second``
    and free slip (free slip only with ``free``); ``resolutions`` default to 20 and 30 on a CPU,
    20, 40 and 80 on a GPU.
    K takes the mean of U over the second half of the run (``k_mean``): from l / a ~ 1 on, U settles
    by t ~ 4000 s only to within +-1.5% (the particles rearrange as they slide past the surface),
    so that its value at one time is not the flow's."""
    a = resolve(get_scenario("cylinder_array").params, {})["radius"]
    resolutions = tuple(resolutions or ((20, 40, 80) if device.startswith("cuda") else (20, 30)))
    free_slip = (float("inf"),) if free else ()
    cases = [(resolutions[0], ratio) for ratio in ratios + free_slip]
    cases += [(n, ratio) for n in resolutions[1:] for ratio in tuple(second) + free_slip]
    table.update(radius=a)
    for n, ratio in cases:
        r = run_case("cylinder_array", {"n_diameter": n, "t_end": t_end, "frames": frames, "slip_length": ratio * a,
                                        "mach": 0.1}, device, log)
        table.setdefault("runs", {}).setdefault(str(n), {})[str(ratio)] = r
        log(f"cylinders, {n} per diameter, l / a = {ratio}: K = {k_mean(r):.3f} from the mean U of the second half "
            f"(spread {r['U_second_half_spread']:.1%}; {r['K']:.3f} at the end); {r['wall_s']:.0f} s")


def k_mean(r: dict) -> float:
    """K of a cylinder-array run ``r`` with U the mean over its second half."""
    return r["K"] * r["U"] / r["U_second_half"]


def chart_slip_cylinders(tables: list, axes):
    (ax,) = axes
    t = tables[-1]
    for (n, runs), marker in zip(t["runs"].items(), "os^"):
        ratios = sorted(float(r) for r in runs if float(r) < float("inf"))
        shown = [max(r, 1e-3) for r in ratios]  # l = 0 drawn at the left edge
        (line,) = ax.semilogx(shown, [k_mean(runs[str(r)]) for r in ratios], marker + "-",
                              label=f"{n} per diameter")
        if "inf" in runs:
            ax.axhline(k_mean(runs["inf"]), ls=":", color=line.get_color(),
                       label=f"free slip (beta = 0), {n} per diameter")
    c = math.pi * t["radius"] ** 2 / 0.1 ** 2
    grid = np.logspace(-3, 1, 60)
    ax.semilogx(grid, [kuwabara_slip_drag(c, r) for r in grid], "k--", lw=0.8, label="Kuwabara's cell model with slip")
    ax.set(xlabel="slip length l / a (l = 0 drawn at 1e-3)", ylabel="K = F L^2 / (nu <U>), <U> over the second half",
           title="square array of cylinders, c = 0.1257, Navier walls")
    ax.legend(fontsize=7)


def summary_slip_cylinders(table: dict) -> list:
    runs = table["runs"]
    first, *others = runs
    k = {float(r): k_mean(v) for r, v in runs[first].items()}
    spread = max(v["U_second_half_spread"] for n in runs for v in runs[n].values())
    ratios = sorted(r for r in k if r < float("inf"))
    falls = all(k[b] < k[a] for a, b in zip(ratios, ratios[1:]))
    rows = [(f"cylinder array with slip, {first} per diameter, {table['parameters']['t_end']:g} s: K at l/a = "
             + ", ".join(f"{r:g}" for r in ratios),
             " / ".join(f"{k[r]:.2f}" for r in ratios) + ("; falls monotonically" if falls else "; NOT monotonic")
             + f" (U over the second half of each run, spread up to {spread:.1%})", "monotonic")]
    if float("inf") in k:
        rows.append(("... K at the largest l/a / K with free slip (beta = 0)", f"{k[ratios[-1]] / k[float('inf')]:.4f}",
                     "5%"))
        c = math.pi * table["radius"] ** 2 / 0.1 ** 2
        rows.append(("... K / Kuwabara's cell model with slip (an estimate: 1.5% above Sangani-Acrivos at l = 0), "
                     "l/a = 1 and free slip",
                     f"{k[1.0] / kuwabara_slip_drag(c, 1.0):.3f} / {k[float('inf')] / kuwabara_slip_drag(c, math.inf):.3f}"
                     if 1.0 in k else f"{k[float('inf')] / kuwabara_slip_drag(c, math.inf):.3f}", "reported"))
    if 0.0 in k and 0.001 in k:
        rows.append(("... K at l/a = 0.001 (through the slip friction) / K of the no-slip wall",
                     f"{k[0.001] / k[0.0]:.4f}", "2%"))
    for coarse, n in zip([first] + others, others):  # each resolution against the one before it
        pairs = [(float(r), k_mean(v) / k_mean(runs[coarse][r])) for r, v in runs[n].items() if r in runs[coarse]]
        rows.append((f"... K at {n} / at {coarse} per diameter, l/a = " + ", ".join(f"{r:g}" for r, _ in pairs),
                     " / ".join(f"{q:.4f}" for _, q in pairs), "2%"))
    return rows


register("slip-startup-order", slip_startup_order, chart_slip_startup_order, 1, summary_slip_startup_order)
register("slip-cylinders", slip_cylinders, chart_slip_cylinders, 1, summary_slip_cylinders)
