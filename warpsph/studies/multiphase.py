"""Validation studies of pairwise-force SPH: the Kirkwood-Buff surface tension of a slab with each
shape, Young-Laplace over radii and density ratios, static contact angles, the drop's stability
map, and the drop's accuracy against speed."""

from functools import partial
import math
import time

import numpy as np

from warpsph.measure import contact_angle, laplace_jump
from warpsph.params import resolve
from warpsph.scenarios import get_scenario
from warpsph.studies.registry import register
from warpsph.run import solver_for
from warpsph.studies.relax import NU, relax

SETTLED = 1.0  # degrees: the contact angle is settled when the means of the last two fifths differ less


def drop_laplace(solver, p: dict) -> list:
    """[pressure jump [Pa], equivalent radius [m]] of the drop now (n and P are those of the last step)."""
    s = solver.state
    dp, radius = laplace_jump(s.x.numpy(), s.phase.numpy(), s.n.numpy(), solver.particle_stress(), p["dim"],
                              p["dx"], p["h_int_over_dx"] * p["dx"] + 2 * p["dx"], p["n_x"] * p["dx"])
    return [dp, radius]


def wall_angle(solver, p: dict) -> float:
    """Contact angle [degrees] of the wall drop now (wall plane y = 0, the layer h_int above it left out)."""
    x = solver.state.x.numpy()[:, :3 if p["dim"] == 3 else 2]
    return contact_angle(x, solver.state.phase.numpy(), 0, 1, p["dx"], 0.0, p["h_int_over_dx"] * p["dx"],
                         p["n_x"] * p["dx"])


def drop_overrides(radius_dx: float, sigma: float = 1e-5, **extra) -> dict:
    """A drop of R = radius_dx particle spacings in a box of 2 R + 40 spacings (gaussian shape)."""
    side = int(2 * radius_dx + 40)
    return {"shape": "gaussian", "n_x": side, "n_y": side, "drop_radius": radius_dx * 1e-5, "sigma": sigma, **extra}


def laplace_summary(run: dict, sigma: float) -> dict:
    """Mean pressure jump and radius over the second half of the samples, with the jump's standard error."""
    v = np.asarray(run["values"])
    if len(v) < 4:
        return {"dp": float("nan"), "radius": float("nan"), "dp_se": float("nan"), "ratio": float("nan")}
    tail = v[len(v) // 2:]
    dp, radius = float(tail[:, 0].mean()), float(tail[:, 1].mean())
    return {"dp": dp, "radius": radius, "dp_se": float(tail[:, 0].std() / math.sqrt(len(tail))),
            "ratio": dp * radius / sigma}


def fit_slope(inverse_radius, dp) -> float:
    """Least-squares slope of dp against 1/R with an intercept (the drop's pressures carry an offset)."""
    return float(np.polyfit(np.asarray(inverse_radius), np.asarray(dp), 1)[0])


def young_laplace(table: dict, device: str, log=print, steps: int = 80000, ratios=(1.0, 0.1, 10.0),
                  limit_ratios=(1e-2, 3e-3, 1e-3)):
    """Pressure jump against 1/R for R/dx = 10, 20, 30 at density ratios (fluid b / fluid a)
    ``ratios``: slope / sigma (2D, gaussian shape); then the drop R = 20 dx at ``limit_ratios``,
    lower ones, until it fails."""
    sigma = 1e-5
    for ratio in ratios:
        rows = []
        table[f"{ratio:g}"] = {"slope_over_sigma": float("nan"), "drops": rows}
        for radius in (10, 20, 30):
            run = relax("drop", drop_overrides(radius, density_ratio=ratio), device, steps, 40, drop_laplace)
            rows.append({"radius_dx": radius, **laplace_summary(run, sigma), "wall_s": run["wall_s"],
                         "failure": run["failure"], "series": run["values"]})
            log(f"ratio {ratio:g}, R = {radius} dx: dp R / sigma = {rows[-1]['ratio']:.3f} {run['failure']}")
        ok = [r for r in rows if not r["failure"]]
        slope = fit_slope([1 / r["radius"] for r in ok], [r["dp"] for r in ok]) / sigma if len(ok) == 3 else float("nan")
        table[f"{ratio:g}"]["slope_over_sigma"] = slope
        log(f"density ratio {ratio:g}: slope of dp against 1/R = {slope:.4f} sigma")
    limits = table["limits"] = []
    for ratio in limit_ratios:
        run = relax("drop", drop_overrides(20, density_ratio=ratio), device, steps // 2, 20, drop_laplace)
        limits.append({"density_ratio": ratio, **laplace_summary(run, sigma), "failure": run["failure"]})
        log(f"density ratio {ratio:g}, R = 20 dx: dp R / sigma = {limits[-1]['ratio']:.3f} {run['failure']}")


def depinning_kT(overrides: dict, thermal_speed: float) -> float:
    """kB T [J] at which a wall-drop particle's thermal speed (kB T / m)^(1/2) is ``thermal_speed``
    times the capillary speed (the scenario's v_max)."""
    sc = get_scenario("wall_drop")
    fluid = sc.setup(resolve(sc.params, {"nu": NU, **overrides})).model.fluid
    return fluid.rho0 * fluid.dx**fluid.dim * (thermal_speed * fluid.v_max) ** 2


WALL_DROP_STARTS = {30: ("film", "block"), 60: ("film", "block"), 90: ("film", "column"), 120: ("block", "column"),
                    150: ("block", "column")}  # a start below and one above theta0 for each angle


def contact_angles(table: dict, device: str, log=print, steps: int = 100000, dims=(2, 3),
                   angles=(30, 60, 90, 120, 150), thermal_speed: float = 0.1, radius_dx: int = 20,
                   radii_3d=(10, 15), max_wall_s: float = math.inf, slip_length_dx: float = 0.0):
    """Static contact angle of a wall drop for theta0 = 30 ... 150 degrees (2D, R = radius_dx dx in
    a box of 6 R by 2.4 R, ``steps`` steps) and 60, 90, 120 (3D, R = each of ``radii_3d`` dx, box
    4 R by 2.4 R, steps / 2 (R / 10)^2: the viscous time grows as R^2), each relaxed from two
    starting shapes on either side of theta0. Without thermal motion the particle wall pins the
    contact line (spreading stops above theta0, receding below, 10-15 degrees apart); a random
    stress at a thermal speed of ``thermal_speed`` times the capillary speed frees it, and both
    starts settle to one angle. The measured angle is the mean of the two settled angles (each the
    mean over the last fifth of the run), half their difference its uncertainty. The walls slip
    with Navier slip length ``slip_length_dx`` dx (0: no slip)."""
    groups = [(2, radius_dx, (30, 60, 90, 120, 150), steps)] + [(3, r, (60, 90, 120), int(steps / 2 * (r / 10) ** 2))
                                                               for r in radii_3d]
    table["slip_length_dx"] = slip_length_dx
    for dim, radius, thetas, dim_steps in groups:
        box = {"n_x": (6 if dim == 2 else 4) * radius, "n_y": int(2.4 * radius), "drop_radius": radius * 1e-5,
               "slip_length": slip_length_dx * 1e-5}
        cases = [(theta, start) for theta in thetas if dim in dims and theta in angles
                 for start in WALL_DROP_STARTS[theta]]
        runs = []
        for theta, start in cases:
            over = {"shape": "gaussian", "theta0": theta, "dim": dim, "start": start, "seed": 1, **box}
            over["kT"] = depinning_kT(over, thermal_speed)
            runs.append(relax("wall_drop", over, device, dim_steps, 50, wall_angle, max_wall_s=max_wall_s))
        sides = {}
        for (theta, start), run in zip(cases, runs):
            v = np.asarray(run["values"])
            fifth = max(len(v) // 5, 1)
            last, before = float(v[-fifth:].mean()), float(v[-2 * fifth:-fifth].mean())
            side = {"start": start, "theta": last, "drift": last - before, "settled": abs(last - before) < SETTLED,
                    "series": run["values"], "steps": run["steps"], "wall_s": run["wall_s"], "failure": run["failure"]}
            sides.setdefault(theta, []).append(side)
            log(f"{dim}D R = {radius} dx, theta0 = {theta}, from a {start}: theta = {last:.1f} (last fifth; "
                f"{last - before:+.2f} over the one before: {'settled' if side['settled'] else 'NOT settled'}) "
                f"{run['failure']}")
        for theta, runs_of_theta in sides.items():
            measured = [side["theta"] for side in runs_of_theta]
            mid, half = 0.5 * (max(measured) + min(measured)), 0.5 * (max(measured) - min(measured))
            table.setdefault("angles", {})[f"{dim}d-{theta}-r{radius}"] = {
                "theta0": theta, "dim": dim, "radius_dx": radius, "theta": mid, "hysteresis": half, "sides": runs_of_theta}
            log(f"{dim}D R = {radius} dx, theta0 = {theta}: theta = {mid:.1f} +- {half:.1f} (error {mid - theta:+.1f})")


def drop_stability(table: dict, device: str, log=print, steps: int = 3000, radius_dx: float = 8,
                   sigma_factors=(0.25, 1.0, 4.0, 16.0), dt_factors=(1.0, 2.0, 4.0, 8.0, 12.0, 16.0)):
    """Stable/unstable map of a drop (square start, R = radius_dx) against dt, in units of the
    stability limit at the reference sigma0, and sigma: a run is unstable when a criterion stops it
    (the message is kept); its dp R / sigma at the end is kept too."""
    sigma0 = 1e-5
    rows = []
    table.update({"rows": rows, "radius_dx": radius_dx, "steps": steps})
    sc = get_scenario("drop")
    limit0 = min(sc.setup(resolve(sc.params, {"nu": NU, **drop_overrides(radius_dx)})).model.dt_limits().values())
    for factor_sigma in sigma_factors:
        sigma = factor_sigma * sigma0
        over = drop_overrides(radius_dx, sigma=sigma)
        limits = sc.setup(resolve(sc.params, {"nu": NU, **over})).model.dt_limits()
        limit = min(limits.values())
        for factor_dt in dt_factors:
            run = relax("drop", over, device, steps, 10, drop_laplace, dt_factor=factor_dt * limit0 / limit)
            s = laplace_summary(run, sigma)
            rows.append({"sigma_factor": factor_sigma, "dt_factor": factor_dt, "limit_factor": limit / limit0,
                         "limit": min(limits, key=limits.get), "stable": not run["failure"], "ratio": s["ratio"],
                         "failure": run["failure"]})
            log(f"sigma x{factor_sigma:g}, dt = {factor_dt:g} x limit(sigma0) ({factor_dt * limit0 / limit:.2f} x its "
                f"own {rows[-1]['limit']} limit): {'stable' if not run['failure'] else 'UNSTABLE'}, "
                f"dp R / sigma = {s['ratio']:.3f} {run['failure']}")


def drop_accuracy_speed(table: dict, device: str, log=print, radii=(10, 15, 20, 30), reference_dx: int = 20,
                        reference_steps: int = 60000):
    """Error of sigma from the Young-Laplace jump of one drop (R = 2e-4 m) against wall-clock time, at
    R/dx = ``radii``, each run to the same physical time: ``reference_steps`` steps of the drop at
    R/dx = ``reference_dx`` (the time step shrinks with dx, so finer drops take more steps). The
    error's standard error is the pressure jump's over the averaged samples (``laplace_summary``)."""
    sc = get_scenario("drop")

    def overrides(radius_dx):
        return {**drop_overrides(radius_dx), "dx": 2e-4 / radius_dx, "drop_radius": 2e-4}

    def dt_of(radius_dx):
        return min(sc.setup(resolve(sc.params, {"nu": NU, **overrides(radius_dx)})).model.dt_limits().values())

    t_end = reference_steps * dt_of(reference_dx)
    rows = []
    table.update({"t_end": t_end, "rows": rows})
    for radius_dx in radii:
        n = math.ceil(t_end / dt_of(radius_dx) / 20) * 20  # a whole number of the 20 samples
        run = relax("drop", overrides(radius_dx), device, n, 20, drop_laplace, dt_factor=t_end / (n * dt_of(radius_dx)))
        sigma = overrides(radius_dx)["sigma"]  # [N/m]
        s = laplace_summary(run, sigma)
        rows.append({"radius_dx": radius_dx, "error": abs(s["ratio"] - 1), "error_se": s["dp_se"] * s["radius"] / sigma,
                     "wall_s": run["wall_s"], "steps": n, "t_end": n * run["dt"], "particles": run["particles"],
                     "failure": run["failure"]})
        log(f"R/dx = {radius_dx}: |sigma_YL / sigma - 1| = {rows[-1]['error']:.4f} +- {rows[-1]['error_se']:.4f} in "
            f"{run['wall_s']:.1f} s ({n} steps to t = {n * run['dt']:.4g} s, {run['particles']} particles, {device})")


def slab_shapes(table: dict, device: str, log=print, steps: int = 4000, every: int = 50, last: int = 30):
    """PF-SPH slab (the scenario's defaults) with the cosine and the gaussian shape: the particle
    number density across the interfaces (density deficit), the Kirkwood-Buff sigma against time
    (its value: the mean of the ``last`` samples, every ``every`` steps), and the cost per step."""
    for shape in ("cosine", "gaussian"):
        solver, p, setup = solver_for("slab", {"shape": shape}, device)
        dt = min(setup.model.dt_limits().values())
        solver.initialise(dt)
        side_y = p["n_y"] * p["dx"]
        sampled, sigma = [], []
        t0 = time.perf_counter()
        for step in range(steps):
            solver.advance(dt, step, 1)
            if step % every == 0:
                pn, pt = solver.pressure_tensor()[[1, 0]]
                sampled.append(step)
                sigma.append(0.5 * side_y * (pn - pt) / p["sigma"])
        wall = time.perf_counter() - t0
        solver.check()
        n = solver.state.n.numpy() * p["dx"] ** 2
        table[shape] = {"sigma_over_prescribed": float(np.mean(sigma[-last:])), "n_min": float(n.min()),
                        "n_max": float(n.max()), "ms_per_step": wall / steps * 1e3, "steps": sampled, "sigma": sigma,
                        "y_over_dx": (solver.state.x.numpy()[:, 1] / p["dx"]).tolist(), "n_dx2": n.tolist()}
        log(f"{shape}: sigma_KB / sigma = {np.mean(sigma[-last:]):.4f}; n dx^2 from {n.min():.4f} to {n.max():.4f}; "
            f"{wall / steps * 1e3:.2f} ms/step on {device}")


def chart_slab_shapes(tables: list, ax):
    table = tables[-1]
    for shape, colour in (("cosine", "C0"), ("gaussian", "C1")):
        r = table[shape]
        ax[0].plot(r["y_over_dx"], r["n_dx2"], ".", ms=2, color=colour, label=shape)
        ax[1].plot(r["steps"], r["sigma"], color=colour,
                   label=f"{shape}: {r['sigma_over_prescribed']:.3f} ({r['ms_per_step']:.2f} ms/step)")
    ax[0].set(xlabel="y / dx", ylabel="n dx^2 (1 in the bulk)", title="number density across the two interfaces")
    ax[0].legend()
    ax[1].axhspan(0.95, 1.05, color="g", alpha=0.15)
    ax[1].set(xlabel="step", ylabel="Kirkwood-Buff sigma / prescribed", title="surface tension (2D slab, h_int = 4.5 dx)")
    ax[1].legend()


# --- charts ----------------------------------------------------------------------------------


def chart_young_laplace(tables: list, ax_pair):
    table = tables[-1]
    ax, ax2 = ax_pair
    dx, sigma = 1e-5, 1e-5  # the drops' spacing [m] and surface tension [N] (drop_overrides, young_laplace)
    ratios = [(key, colour) for key, colour in (("1", "C0"), ("0.1", "C1"), ("10", "C2")) if key in table]
    for key, colour in ratios:
        drops = [d for d in table[key]["drops"] if not d["failure"]]
        ax.errorbar([dx / d["radius"] for d in drops], [d["dp"] * dx / sigma for d in drops],
                    yerr=[d["dp_se"] * dx / sigma for d in drops], fmt="o", color=colour,
                    label=f"rho_b/rho_a = {key}: slope {table[key]['slope_over_sigma']:.3f} sigma")
    x = np.linspace(0, 0.11, 10)
    ax.plot(x, x, "k--", lw=1, label="Young-Laplace dp = sigma / R")
    radii = sorted({d["radius_dx"] for key, _ in ratios for d in table[key]["drops"]})
    ax.set(xlabel="dx / R", ylabel="dp dx / sigma", title=f"2D drops, R/dx = {', '.join(f'{r:g}' for r in radii)}")
    ax.legend(fontsize=8)
    for key, colour in ratios:
        for d in table[key]["drops"]:
            v = np.asarray(d["series"])
            if len(v):
                ax2.plot(v[:, 0] * v[:, 1] / sigma, color=colour, alpha=0.4 + d["radius_dx"] / 60)
    ax2.axhspan(0.95, 1.05, color="g", alpha=0.15)
    ax2.set(xlabel="sample (every 1/40 of the run)", ylabel="dp R / sigma", title="relaxation", ylim=(0.5, 1.5))


def chart_contact_angles(tables: list, ax_pair):
    table = tables[-1]["angles"]
    ax, ax2 = ax_pair
    groups = sorted({(r["dim"], r["radius_dx"]) for r in table.values()})
    for (dim, radius), marker in zip(groups, "osD^v"):
        rows = [r for r in table.values() if (r["dim"], r["radius_dx"]) == (dim, radius)]
        ax.errorbar([r["theta0"] + 2 * (dim - 2) for r in rows], [r["theta"] - r["theta0"] for r in rows],
                    yerr=[r["hysteresis"] for r in rows], fmt=marker, ms=7, capsize=4,
                    label=f"{dim}D, R = {radius} dx (bar: the two starts)")
    ax.axhline(0, color="k", lw=1)
    ax.axhspan(-5, 5, color="g", alpha=0.15, label="+- 5 degrees")
    ax.set(xlabel="prescribed theta0 [deg] (3D points shifted 2 degrees)", ylabel="theta - theta0 [deg] (circle fit)",
           xlim=(0, 180), ylim=(-10, 10), title="static contact angle: error")
    ax.legend(fontsize=8)
    for k, r in enumerate(table.values()):
        for side in r["sides"]:
            ax2.plot(side["steps"], side["series"], "-" if r["dim"] == 2 else ":", color=f"C{k}",
                     label=f"{r['dim']}D R{r['radius_dx']} {r['theta0']}" if side is r["sides"][0] else None)
        ax2.axhline(r["theta0"], color="grey", lw=0.5)
    ax2.set(xlabel="step", ylabel="theta [deg]", title="settling of the wall drops")
    ax2.legend(fontsize=6, ncol=3)


def chart_drop_stability(tables: list, ax_pair):
    table = tables[-1]
    ax, ax2 = ax_pair
    rows = table["rows"]
    for r in rows:
        ax.plot(r["sigma_factor"], r["dt_factor"], "o" if r["stable"] else "x", color="C2" if r["stable"] else "C3",
                ms=8)
    sig = sorted({r["sigma_factor"] for r in rows})
    lim = [next(r["limit_factor"] for r in rows if r["sigma_factor"] == s) for s in sig]
    ax.plot(sig, lim, "k--", label="time-step limit (acoustic, capillary, viscous)")
    ax.set(xscale="log", xlabel="sigma / sigma0", ylabel="dt / limit(sigma0)",
           title=f"drop R = {table['radius_dx']:g} dx, {table['steps']} steps: o stable, x stopped")
    ax.legend(fontsize=8)
    ax2.axis("off")
    failures = sorted({r["failure"].split(": ", 2)[-1] for r in rows if r["failure"]})
    ax2.text(0, 1, "criteria that stopped the unstable runs:\n" + "\n".join(f"- {f[:90]}" for f in failures),
             va="top", fontsize=8, wrap=True)


def chart_drop_accuracy_speed(tables: list, axes):
    (ax,) = axes
    for table, marker in zip(tables, "os^v"):
        rows = [r for r in table["rows"] if not r["failure"]]
        ax.errorbar([r["wall_s"] for r in rows], [max(r["error"], 1e-4) for r in rows], fmt=marker + "-",
                    yerr=[r.get("error_se", 0.0) for r in rows], capsize=3, label=table["device_name"])
        for r in rows:
            ax.annotate(f"R/dx={r['radius_dx']}", (r["wall_s"], max(r["error"], 1e-4)), fontsize=8)
    ax.set(xscale="log", yscale="log", xlabel="wall-clock time [s]", ylabel="|sigma_YL / sigma - 1| (bars: standard error)",
           title="2D drop: accuracy against speed")
    ax.legend()


def summary_slab_shapes(table: dict) -> list:
    return [("Kirkwood-Buff sigma, 2D slab, gaussian (cosine) shape, / prescribed",
             f"{table['gaussian']['sigma_over_prescribed']:.3f} ({table['cosine']['sigma_over_prescribed']:.3f})",
             "5% (15%)")]


def summary_young_laplace(table: dict) -> list:
    ratios = [k for k in ("1", "0.1", "10") if k in table]
    rows = [(f"Young-Laplace, 2D drops R/dx = 10, 20, 30, rho_b/rho_a = {' / '.join(ratios)}: slope of dp against 1/R",
             " / ".join(f"{table[k]['slope_over_sigma']:.3f}" for k in ratios) + " sigma", "5%")]
    if table.get("limits"):
        rows.append(("drop R = 20 dx at lower rho_b/rho_a = " + " / ".join(f"{r['density_ratio']:g}" for r in table["limits"]),
                     "dp R / sigma " + " / ".join(f"{r['ratio']:.2f}" for r in table["limits"]), "study: where it fails"))
    return rows


def summary_contact_angles(table: dict) -> list:
    rows = []
    groups = sorted({(r["dim"], r["radius_dx"]) for r in table["angles"].values()})
    for dim, radius in groups:
        angles = sorted((r for r in table["angles"].values() if (r["dim"], r["radius_dx"]) == (dim, radius)),
                        key=lambda r: r["theta0"])
        walls = f" on Navier walls of slip length {table['slip_length_dx']:g} dx" if table.get("slip_length_dx") else ""
        rows.append((f"thermal contact angles{walls}, {dim}D, R = {radius} dx: theta0 = " + " / ".join(
            f"{r['theta0']}" for r in angles), " / ".join(f"{r['theta']:.1f}" for r in angles) +
            f" (starts within {max(2 * r['hysteresis'] for r in angles):.1f} degrees)", "5 degrees"))
    return rows


def summary_drop_stability(table: dict) -> list:
    stable = [r["dt_factor"] / r["limit_factor"] for r in table["rows"] if r["stable"]]
    broken = [r for r in table["rows"] if not r["stable"]]
    first = min(broken, key=lambda r: r["dt_factor"] / r["limit_factor"]) if broken else None
    criterion = first["failure"].split(": ", 2)[-1].split(" (")[0] if first else ""
    return [(f"drop stability, R = {table['radius_dx']:g} dx, {table['steps']} steps, dt against its own limit",
             f"stable up to {max(stable):.3g}x" + (f"; stopped from {first['dt_factor'] / first['limit_factor']:.3g}x "
                                                   f"({criterion})" if first else ""), "study: where it fails")]


def summary_drop_accuracy_speed(table: dict) -> list:
    rows = [r for r in table["rows"] if not r["failure"]]
    return [(f"drop R = 2e-4 m to t = {table['t_end']:.3g} s at R/dx = " + " / ".join(str(r["radius_dx"]) for r in rows)
             + ": |sigma_YL / sigma - 1|", " / ".join(f"{r['error']:.3f}" + (f" +- {r['error_se']:.3f}" if "error_se" in r
                                                                          else "") for r in rows) + " in " + " / ".join(
                 f"{r['wall_s']:.3g}" for r in rows) + " s", "chart")]


register("slab-shapes", slab_shapes, chart_slab_shapes, 2, summary_slab_shapes)
register("young-laplace", young_laplace, chart_young_laplace, 2, summary_young_laplace)
register("contact-angles", contact_angles, chart_contact_angles, 2, summary_contact_angles)
# the same at R = 12 dx, 2D, 6000 steps: a CPU run of about 20 minutes
register("contact-angles-r12", partial(contact_angles, steps=6000, dims=(2,), radius_dx=12), chart_contact_angles, 2,
         summary_contact_angles)
# the 2D drop at 60 on walls that slip by 2 dx (the contact line slides; warpsph.terms.navier_slip with its noise)
register("contact-angles-slip", partial(contact_angles, steps=6000, dims=(2,), angles=(60,), radius_dx=12,
                                        slip_length_dx=2.0), chart_contact_angles, 2, summary_contact_angles)
register("drop-stability", drop_stability, chart_drop_stability, 2, summary_drop_stability)
register("drop-accuracy-speed", drop_accuracy_speed, chart_drop_accuracy_speed, 1, summary_drop_accuracy_speed)
