"""Validation studies: parameter sweeps that print their numbers and draw their charts.

    warpsph validate STUDY [--out docs/figures] [--device cpu]

Each study returns its table (a dict of lists) and writes one PNG; ``STUDIES`` lists them.
"""

import tempfile
import time

import h5py
import numpy as np

from warpsph.analytic import couette_startup, poiseuille_startup
from warpsph.measure import kinetic_temperature
from warpsph.params import resolve
from warpsph.plots import pyplot, save
from warpsph.run import run
from warpsph.scenarios import get_scenario
from warpsph.solver import InstabilityError, Solver
from warpsph.state import ParticleState


def channel_convergence(out: str, device: str, log=print) -> dict:
    """Poiseuille and Couette: profiles against the series at 40 across, and the L2 error against
    resolution (20, 40, 80 across) at each output time."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    table = {}
    for name, series, ax in (("poiseuille", poiseuille_startup, axes[0]), ("couette", couette_startup, axes[1])):
        sc = get_scenario(name)
        for n in (20, 40, 80):
            with tempfile.TemporaryDirectory() as tmp:
                res = run(sc, {"n_across": n}, out_dir=tmp, device=device, quiet=True, log=lambda *_: None)
                if n == 40:
                    with h5py.File(res.path) as f:
                        g = f["particles/all"]
                        p = resolve(sc.params, {})
                        kw = ({"force": p["force"]} if name == "poiseuille" else {"wall_speed": p["wall_speed"]})
                        yy = np.linspace(0, p["width"], 200)
                        for k, t in enumerate(g["position/time"][:]):
                            if t <= 0:
                                continue
                            fl = g["species/value"][k] == 0
                            ax.plot(g["position/value"][k][fl, 1] * 1e3, g["velocity/value"][k][fl, 0] * 1e6, ".", ms=3)
                            ax.plot(yy * 1e3, series(yy, t, nu=p["nu"], width=p["width"], **kw) * 1e6, "k-", lw=0.8)
            table[f"{name}_{n}"] = res.results["l2_error"].tolist()
            log(f"{name} {n} across: L2 error at t = {res.results['time'].tolist()}: "
                + " ".join(f"{e:.2e}" for e in res.results["l2_error"]) + f"  ({res.wall_time:.1f} s)")
        ax.set(xlabel="y [mm]", ylabel="v_x [um/s]", title=f"{name}, 40 across: SPH (dots), series (lines)")
    times = res.results["time"]
    for name, marker in (("poiseuille", "o-"), ("couette", "s--")):
        for k, t in enumerate(times):
            axes[2].loglog([20, 40, 80], [table[f"{name}_{n}"][k] for n in (20, 40, 80)], marker, label=f"{name} t={t:g} s")
    axes[2].loglog([20, 80], [2e-3, 2e-3 / 16], "k:", label="order 2")
    axes[2].set(xlabel="particles across", ylabel="relative L2 error", title="convergence")
    axes[2].legend(fontsize=7)
    save(fig, f"{out}/channel_convergence.png")
    return table


def fdt_timestep(out: str, device: str, log=print) -> dict:
    """Kinetic temperature / kT of the 2D thermal box against dt / (viscous limit)."""
    sc = get_scenario("thermal_box")
    fractions = [0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 4.5, 5.0, 6.0, 8.0]
    table = {"dt_over_limit": [], "T_over_kT": [], "standard_error": [], "status": []}
    for f in fractions:
        p = resolve(sc.params, {"n_side": 16, "seed": 3})
        setup = sc.setup(p)
        state = ParticleState.from_numpy(setup.particles, device)
        solver = Solver(state, setup.fluid, setup.domain, device)
        solver.calibrate_mass()
        dt = f * min(setup.fluid.dt_limits().values())
        solver.initialise(dt)
        every = max(1, round(5 / f))  # samples ~ 5 limit-steps apart: nearly independent
        equilibrate, samples = 40 * every, 300
        temps, status = [], "stable"
        try:
            for step in range(equilibrate + samples * every):
                solver.step(dt, step)
                if step >= equilibrate and (step - equilibrate) % every == 0:
                    temps.append(kinetic_temperature(state.mass.numpy(), state.v.numpy()[None], 2).mean() / p["kT"])
                if step % 50 == 0:
                    solver.check()
            solver.check()
        except InstabilityError as exc:
            status = f"unstable: {exc}"
        if status == "stable" and np.mean(temps) > 2.0:
            status = "unstable: the kinetic temperature grows without bound"
        t = float(np.mean(temps)) if temps and status == "stable" else np.nan
        se = float(np.std(temps) / np.sqrt(len(temps))) if temps else np.nan
        for key, value in zip(table, (f, t, se, status)):
            table[key].append(value)
        log(f"dt = {f:.2f} x limit: T/kT = {t:.4f} +- {se:.4f} ({status})")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    x = np.array(table["dt_over_limit"])
    y = np.array(table["T_over_kT"])
    ax.errorbar(x, y, yerr=2 * np.array(table["standard_error"]), fmt="o-", label="thermal box, 2D, 16 x 16")
    bad = np.isnan(y)
    if bad.any():
        ax.plot(x[bad], np.full(bad.sum(), 1.04), "rx", ms=10, label="unstable (T diverges or NaN)")
    ax.axhspan(0.97, 1.03, color="g", alpha=0.15, label="within 3%")
    ax.set_ylim(0.95, 1.05)
    ax.axvline(1.0, color="k", ls=":", lw=0.8)
    ax.set(xlabel="dt / viscous limit (0.125 h^2 / nu)", ylabel="m <v^2> / kB T", xscale="log",
           title="fluctuation-dissipation against the time step")
    ax.legend()
    save(fig, f"{out}/fdt_timestep.png")
    return table


STUDIES = {"channel-convergence": channel_convergence, "fdt-timestep": fdt_timestep}


def run_study(name: str, out: str, device: str, log=print) -> dict:
    if name not in STUDIES:
        raise ValueError(f"unknown study {name!r}; available: {', '.join(sorted(STUDIES))}")
    t0 = time.perf_counter()
    table = STUDIES[name](out, device, log)
    log(f"{name}: done in {time.perf_counter() - t0:.0f} s; chart in {out}")
    return table


def nonlocal_errors(out: str, device: str, log=print) -> dict:
    """The seed's error decomposition for nonlocal diffusion: error against h at fixed Delta/h,
    against Delta/h at fixed h, against the disorder chi (two kernels), and against wall-clock time."""
    from warpsph.scenarios.nonlocal_diffusion import PARAMS, error

    def err(**kw):
        r = error(resolve(PARAMS, kw), device)
        return r["l2_error"], r["wall_time"]

    table = {}
    plt = pyplot()
    fig, ax = plt.subplots(1, 4, figsize=(20, 4.2))
    ns = [10, 20, 40, 80]
    for case, geometry, marker in (("dirichlet", "square", "o-"), ("dirichlet", "strip", "s-"),
                                   ("neumann", "strip", "^-"), ("neumann", "square", "^--"), ("mixed", "strip", "v-")):
        sizes = ns[:3] if geometry == "square" else ns
        e = [err(case=case, geometry=geometry, n_across=n)[0] for n in sizes]
        order = -np.polyfit(np.log(sizes), np.log(e), 1)[0]
        table[f"{case}_{geometry}_h"] = {"n": sizes, "error": e, "order": order}
        log(f"{case} on the {geometry}, h/dx = 1.5: errors {np.array2string(np.array(e), precision=3)}, order {order:.2f}")
        ax[0].loglog(1.5 / np.array(sizes), e, marker, label=f"{case}, {geometry}: order {order:.2f}")
    ax[0].set(xlabel="h", ylabel="relative L2 error", title="integral error: h at fixed Delta/h = 2/3")
    ax[0].legend(fontsize=8)
    h = 0.075  # fixed; Delta/h from 1/3 to 5/4
    ratios = np.array([3.0, 2.25, 1.5, 1.2, 1.0, 0.8])
    for kernel, marker in (("quintic", "o-"), ("wendland_c2", "s--")):
        e = np.array([err(case="dirichlet", geometry="strip", n_across=round(r / h), h_over_dx=r, kernel=kernel)[0]
                      for r in ratios])
        # the integral error C1 h^2 is the same at every Delta/h: the quadrature part is what the
        # error adds over its value at the finest Delta/h
        extra = np.abs(e[1:] - e[0])
        keep = extra > 1e-3 * e[0]
        slope = np.polyfit(np.log(1 / ratios[1:][keep]), np.log(extra[keep]), 1)[0] if keep.sum() > 1 else np.nan
        table[f"quadrature_{kernel}"] = {"delta_over_h": (1 / ratios).tolist(), "error": e.tolist(), "slope": slope}
        log(f"quadrature, {kernel}: h = {h}, Delta/h = {np.round(1 / ratios, 3)}: errors {np.array2string(e, precision=3)}; "
            f"slope of the excess over Delta/h = 1/3: {slope:.2f}")
        ax[1].loglog(1 / ratios, e, marker, label=f"{kernel}: excess slope {slope:.2f}")
    ax[1].set(xlabel="Delta / h", ylabel="relative L2 error", title=f"quadrature error: Delta/h at fixed h = {h}")
    ax[1].legend(fontsize=8)
    chis = [0.0, 0.05, 0.1, 0.2, 0.3]
    for kernel, marker in (("quintic", "o-"), ("wendland_c2", "s--")):
        e = [float(np.mean([err(case="dirichlet", geometry="square", n_across=20, kernel=kernel, chi=c, seed=s)[0]
                            for s in (1, 2, 3)])) for c in chis]
        table[f"anisotropy_{kernel}"] = {"chi": chis, "error": e}
        log(f"anisotropy, {kernel}, square 20 across, h/dx = 1.5: chi {chis}: errors {np.array2string(np.array(e), precision=3)}")
        ax[2].plot(chis, e, marker, label=kernel)
    ax[2].set(xlabel="chi (displacement / Delta)", ylabel="relative L2 error (mean of 3 seeds)", yscale="log",
              title="anisotropy error: particle disorder")
    ax[2].legend()
    for kernel, marker in (("quintic", "o-"), ("wendland_c2", "s--")):
        pts = [err(case="dirichlet", geometry="square", n_across=n, kernel=kernel) for n in (10, 20, 40, 60)]
        table[f"speed_{kernel}"] = {"n": [10, 20, 40, 60], "error": [p[0] for p in pts], "wall_s": [p[1] for p in pts]}
        log(f"accuracy/time, {kernel}: " + ", ".join(f"{n}: {p[0]:.2e} in {p[1]:.2f} s" for n, p in zip((10, 20, 40, 60), pts)))
        ax[3].loglog([p[1] for p in pts], [p[0] for p in pts], marker, label=f"{kernel} (10, 20, 40, 60 across)")
    ax[3].set(xlabel="wall-clock time on this CPU [s]", ylabel="relative L2 error",
              title="2D Dirichlet: accuracy against time")
    ax[3].legend(fontsize=8)
    save(fig, f"{out}/nonlocal_errors.png")
    return table


STUDIES["nonlocal-errors"] = nonlocal_errors


def slab_shapes(out: str, device: str, log=print) -> dict:
    """PF-SPH slab with the cosine and the gaussian shape: the particle number density across the
    interfaces (density deficit), the Kirkwood-Buff sigma against time, and the cost per step."""
    sc = get_scenario("slab")
    plt = pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2))
    table = {}
    for shape, colour in (("cosine", "C0"), ("gaussian", "C1")):
        p = resolve(sc.params, {"shape": shape})
        setup = sc.setup(p)
        state = ParticleState.from_numpy(setup.particles, device)
        solver = Solver(state, setup.fluid, setup.domain, device)
        solver.calibrate_mass()
        dt = min(setup.fluid.dt_limits().values())
        solver.initialise(dt)
        side_y = p["n_y"] * p["dx"]
        steps, sigma = [], []
        t0 = time.perf_counter()
        for step in range(4000):
            solver.step(dt, step)
            if step % 50 == 0:
                pn, pt = solver.pressure_tensor()[[1, 0]]
                steps.append(step)
                sigma.append(0.5 * side_y * (pn - pt) / p["sigma"])
        wall = time.perf_counter() - t0
        solver.check()
        y = state.x.numpy()[:, 1] / p["dx"]
        n = state.n.numpy() * p["dx"] ** 2
        ax[0].plot(y, n, ".", ms=2, color=colour, label=f"{shape}")
        ax[1].plot(steps, sigma, color=colour, label=f"{shape}: {np.mean(sigma[-30:]):.3f} ({wall / 4000 * 1e3:.2f} ms/step)")
        table[shape] = {"sigma_over_prescribed": float(np.mean(sigma[-30:])), "n_min": float(n.min()),
                        "n_max": float(n.max()), "ms_per_step": wall / 4000 * 1e3}
        log(f"{shape}: sigma_KB / sigma = {np.mean(sigma[-30:]):.4f}; n dx^2 from {n.min():.4f} to {n.max():.4f}; "
            f"{wall / 4000 * 1e3:.2f} ms/step on {device}")
    ax[0].set(xlabel="y / dx", ylabel="n dx^2 (1 in the bulk)", title="number density across the two interfaces")
    ax[0].legend()
    ax[1].axhspan(0.95, 1.05, color="g", alpha=0.15)
    ax[1].set(xlabel="step", ylabel="Kirkwood-Buff sigma / prescribed", title="surface tension (2D slab, h_int = 4.5 dx)")
    ax[1].legend()
    save(fig, f"{out}/slab_shapes.png")
    return table


STUDIES["slab-shapes"] = slab_shapes


from warpsph import studies_json  # noqa: E402  (registers the multiphase studies)

STUDIES.update({name: studies_json.study(name) for name in studies_json.STUDIES})
