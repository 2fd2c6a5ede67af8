"""Validation studies of fluctuating hydrodynamics: the kinetic temperature of a thermal box
against the time step, and the equilibrium statistics (equipartition, mode decay, S_cc)."""

import tempfile

import numpy as np

from warpsph.measure import kinetic_temperature
from warpsph.run import run, solver_for
from warpsph.scenarios import get_scenario
from warpsph.solver import InstabilityError
from warpsph.studies.registry import register


def fdt_timestep(table: dict, device: str, log=print, n_side: int = 16, seed: int = 3,
                 fractions=(0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 4.5, 5.0, 6.0, 8.0)):
    """Kinetic temperature / kT of the 2D thermal box against dt / (its smallest limit, the viscous
    one), with its standard error; a run that breaks a criterion or heats without bound is unstable."""
    rows = table.setdefault("rows", [])
    for f in fractions:
        solver, p, setup = solver_for("thermal_box", {"n_side": n_side, "seed": seed}, device)
        state = solver.state
        dt = f * min(setup.model.dt_limits().values())
        solver.initialise(dt)
        every = max(1, round(5 / f))  # samples ~ 5 limit-steps apart: nearly independent
        equilibrate, samples = 40 * every, 300
        temps, status = [], "stable"
        try:
            for step in range(equilibrate + samples * every):
                solver.advance(dt, step, 1)
                if step >= equilibrate and (step - equilibrate) % every == 0:
                    temps.append(kinetic_temperature(state.mass.numpy(), state.v.numpy()[None], 2).mean() / p["kT"])
                if step % 50 == 0:
                    solver.check()
            solver.check()
        except InstabilityError as exc:
            status = f"unstable: {exc}"
        if status == "stable" and np.mean(temps) > 2.0:
            status = "unstable: the kinetic temperature grows without bound"
        t = float(np.mean(temps)) if temps and status == "stable" else float("nan")
        se = float(np.std(temps) / np.sqrt(len(temps))) if temps else float("nan")
        rows.append({"dt_over_limit": f, "T_over_kT": t, "standard_error": se, "status": status})
        log(f"dt = {f:.2f} x limit: T/kT = {t:.4f} +- {se:.4f} ({status})")


def chart_fdt_timestep(tables: list, axes):
    (ax,) = axes
    rows = tables[-1]["rows"]
    x = np.array([r["dt_over_limit"] for r in rows])
    y = np.array([r["T_over_kT"] for r in rows], dtype=float)
    ax.errorbar(x, y, yerr=2 * np.array([r["standard_error"] for r in rows]), fmt="o-", label="thermal box, 2D, 16 x 16")
    bad = np.isnan(y)
    if bad.any():
        ax.plot(x[bad], np.full(bad.sum(), 1.04), "rx", ms=10, label="unstable (T diverges or NaN)")
    ax.axhspan(0.97, 1.03, color="g", alpha=0.15, label="within 3%")
    ax.set_ylim(0.95, 1.05)
    ax.axvline(1.0, color="k", ls=":", lw=0.8)
    ax.set(xlabel="dt / viscous limit (0.125 h^2 / nu)", ylabel="m <v^2> / kB T", xscale="log",
           title="fluctuation-dissipation against the time step")
    ax.legend()


def summary_fdt_timestep(table: dict) -> list:
    rows = table["rows"]
    within = [r["dt_over_limit"] for r in rows if r["status"] == "stable" and abs(r["T_over_kT"] - 1) < 0.01]
    unstable = [r["dt_over_limit"] for r in rows if r["status"] != "stable"]
    return [("thermal box 2D 16 x 16: kinetic temperature against dt / (the viscous limit)",
             f"within 1% of kT up to {max(within):g}x the limit; unstable from {min(unstable):g}x" if unstable
             else f"within 1% of kT up to {max(within):g}x the limit", "study: where it fails")]


register("fdt-timestep", fdt_timestep, chart_fdt_timestep, 1, summary_fdt_timestep)


def equilibrium(table: dict, device: str, log=print, boxes=((2, 16), (3, 7)), modes_box: int = 12,
                modes_t_end: float = 4.0e-3, modes_frames: int = 6600):
    """Fluctuating hydrodynamics at equilibrium (the thermal_box and concentration_box scenarios,
    the tests' set-ups): the kinetic temperature per component / kT and the Kolmogorov-Smirnov
    p-value of the velocities against N(0, kT/m) in 2D and 3D; nu fitted to the decay of the
    transverse velocity modes at k1 and sqrt(2) k1; S_cc / its prediction in the lower and upper
    halves of k, and the drift of the solute mass."""
    with tempfile.TemporaryDirectory() as out:
        for dim, n in boxes:
            res = run(get_scenario("thermal_box"), {"dim": dim, "n_side": n}, out_dir=out, device=device, quiet=True,
                      log=lambda *_: None).results
            table[f"thermal_{dim}d"] = {"n_side": n, "temperature_over_kT": res["temperature_over_kT"].tolist(),
                                        "ks_p_value": res["ks_p_value"]}
            log(f"thermal box {dim}D, {n}^{dim}: T/kT = {res['temperature_over_kT']}, KS p = {res['ks_p_value']:.3f}")
        res = run(get_scenario("thermal_box"), {"n_side": modes_box, "t_end": modes_t_end, "frames": modes_frames,
                                                "t_equilibrate": 0.02}, out_dir=out, device=device, quiet=True,
                  log=lambda *_: None).results
        table["modes"] = {"n_side": modes_box, "nu_fit_over_nu": (res["nu_fit"] / 1e-6).tolist()}
        log(f"transverse modes: nu fitted / nu = {res['nu_fit'] / 1e-6}")
        res = run(get_scenario("concentration_box"), {"t_end": 1e-3, "frames": 1000, "dt": 6.25e-8}, out_dir=out,
                  device=device, quiet=True, log=lambda *_: None).results
        ratio, k = res["s_cc_over_prediction"], res["k"]
        low = k <= np.median(k)
        table["s_cc"] = {"lower_half": float(ratio[low].mean()), "upper_half": float(ratio[~low].mean()),
                         "solute_mass_drift": res["solute_mass_drift"]}
        log(f"S_cc / prediction: lower half {ratio[low].mean():.3f}, upper half {ratio[~low].mean():.3f}")


def chart_equilibrium(tables: list, axes):
    (ax,) = axes
    table = tables[-1]
    labels, values = [], []
    for dim in (2, 3):
        for a, t in enumerate(table[f"thermal_{dim}d"]["temperature_over_kT"]):
            labels.append(f"T_{'xyz'[a]}/kT {dim}D")
            values.append(t)
    labels += ["nu fit/nu k1", "nu fit/nu sqrt2 k1", "S_cc low k", "S_cc high k"]
    values += table["modes"]["nu_fit_over_nu"] + [table["s_cc"]["lower_half"], table["s_cc"]["upper_half"]]
    ax.bar(range(len(values)), np.asarray(values) - 1.0, color="C0")
    ax.set_xticks(range(len(values)), labels, rotation=60, fontsize=7)
    ax.axhline(0, color="k", lw=0.8)
    ax.set(ylabel="measured / predicted - 1", title="fluctuating hydrodynamics at equilibrium")


def summary_equilibrium(table: dict) -> list:
    temps = [t for dim in (2, 3) for t in table[f"thermal_{dim}d"]["temperature_over_kT"]]
    return [("equipartition m<v_a^2>/kB T, thermal box 2D (16^2) and 3D (7^3), each component",
             f"{min(temps):.3f} to {max(temps):.3f}", "3%"),
            ("transverse velocity modes: fitted nu / nu at k1, sqrt(2) k1", ", ".join(
                f"{v:.3f}" for v in table["modes"]["nu_fit_over_nu"]), "10%"),
            ("S_cc / (C0 (1 - C0) / N_m), lower and upper half of k; drift of sum m C",
             f"{table['s_cc']['lower_half']:.3f}, {table['s_cc']['upper_half']:.3f}; "
             f"{table['s_cc']['solute_mass_drift']:.1e}", "10%; 1e-6")]


register("equilibrium", equilibrium, chart_equilibrium, 1, summary_equilibrium)
