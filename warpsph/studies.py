"""Validation studies: parameter sweeps that print their numbers and draw their charts.

    warpsph validate STUDY [--out docs/figures] [--device cpu]

Each study returns its table (a dict of lists) and writes one PNG; ``STUDIES`` lists them.
"""

import tempfile
import time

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
                    import h5py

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
