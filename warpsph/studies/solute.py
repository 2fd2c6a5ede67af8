"""Validation studies of the solute at walls and its buoyancy (scenarios/solute.py): the held and
no-flux walls at three resolutions in 2D and 3D, the equilibrium variance next to held walls, the
decay of concentration modes in a fluid at kB T with the flat S_cc beside it, and internal waves."""

import math

import numpy as np

from warpsph.measure import convergence_order
from warpsph.params import resolve
from warpsph.scenarios.solute import (FREQUENCY_BOUND, MODE_RATE_BOUND, MODES_PARAMS, PROFILE_BOUND, RATE_BOUND,
                                      SOLUTE_DRIFT_BOUND, VARIANCE_BOUND, WAVES_PARAMS)
from warpsph.studies.registry import register, run_case


def with_parameters(result: dict, spec: dict, names: tuple) -> dict:
    """``result`` of run_case with the values of parameters ``names`` it ran with."""
    p = resolve(spec, result["overrides"])
    return {**result, "parameters": {name: p[name] for name in names}}

RESOLUTIONS = {2: (10, 20, 40), 3: (10, 20, 40)}  # particles across the channel
NEUMANN_DECAY_TIMES = 36.0  # 23,000 steps at 20 across: more than the 1e4
ROUNDING = (80, (1.0, 0.5, 0.25))  # across, dt / its limit: where the float32 C loses the mode's increments


def solute_walls(table: dict, device: str, log=print):
    """The held channel (dirichlet) at each resolution in 2D and 3D: the slowest mode's decay rate
    and the profile's L2 error at the end (6 decay times) and at its largest over the run (the
    transient); the no-flux channel over 1e4 steps (its mass); the mixed one; the held channel at
    ROUNDING, where C's float32 rounding shows; the variance next to held walls."""
    for dim, ns in RESOLUTIONS.items():
        rows = []
        for n in ns:
            r = run_case("solute_channel", {"dim": dim, "n_across": n}, device, log)
            r["n_across"] = n
            rows.append(r)
            log(f"solute-walls, {dim}D held, {n} across: lambda / exact - 1 = {r['decay_rate'] / r['exact_rate'] - 1:+.2e}, "
                f"L2 at the end {r['l2_error'][-1]:.2e}, largest {max(r['l2_error']):.2e}; {r['wall_s']:.0f} s")
        table[f"dirichlet_{dim}d"] = {
            "runs": rows, "transient_order": convergence_order(ns, [max(r["l2_error"]) for r in rows]),
            "rate_order": convergence_order(ns, [abs(r["decay_rate"] / r["exact_rate"] - 1) for r in rows])}
    for walls, extra in (("neumann", {"decay_times": NEUMANN_DECAY_TIMES, "frames": 36}), ("mixed", {})):
        r = run_case("solute_channel", {"walls": walls, **extra}, device, log)
        table[walls] = r
        log(f"solute-walls, {walls}: lambda / exact - 1 = {r['decay_rate'] / r['exact_rate'] - 1:+.2e}, drift "
            f"{r['solute_drift']:.2e} over {r['steps']} steps")
    n, fractions = ROUNDING
    table["rounding"] = []
    for fraction in fractions:
        r = run_case("solute_channel", {"n_across": n, "dt_over_limit": fraction}, device, log)
        r["dt_over_limit"] = fraction
        table["rounding"].append(r)
        log(f"solute-walls, {n} across at dt = {fraction:g} x the limit: lambda / exact - 1 = "
            f"{r['decay_rate'] / r['exact_rate'] - 1:+.2e} over {r['steps']} steps")
    r = run_case("solute_wall_noise", {}, device, log)
    table["noise"] = r
    log(f"solute-walls, variance next to held walls: {np.round(r['variance_over_prediction'], 4)} +- "
        f"{np.round(r['variance_error'], 4)}")


def chart_solute_walls(tables: list, axes):
    for table in tables:
        for dim, marker in ((2, "o-"), (3, "s--")):
            t = table[f"dirichlet_{dim}d"]
            ns = [r["n_across"] for r in t["runs"]]
            axes[0].loglog(ns, [abs(r["decay_rate"] / r["exact_rate"] - 1) for r in t["runs"]], marker,
                           label=f"{dim}D: |lambda / exact - 1|, order {t['rate_order']:.2f}")
            axes[0].loglog(ns, [max(r["l2_error"]) for r in t["runs"]], marker, alpha=0.5,
                           label=f"{dim}D: largest L2 error of C, order {t['transient_order']:.2f}")
            axes[0].loglog(ns, [r["l2_error"][-1] for r in t["runs"]], marker, alpha=0.3,
                           label=f"{dim}D: L2 error at 6 decay times")
        for walls, marker in (("neumann", "^-"), ("mixed", "v-")):
            r = table[walls]
            axes[1].semilogy(np.array(r["time"]) * r["exact_rate"], np.array(r["mode_amplitude"]) / 0.1, marker, ms=3,
                             label=f"{walls}: lambda {r['decay_rate'] / r['exact_rate'] - 1:+.2%}")
        r = table["dirichlet_2d"]["runs"][1]
        axes[1].semilogy(np.array(r["time"]) * r["exact_rate"], np.array(r["mode_amplitude"]) / 0.1, "o-", ms=3,
                         label=f"held, 2D 20 across: lambda {r['decay_rate'] / r['exact_rate'] - 1:+.2%}")
        r0 = table["rounding"]
        axes[0].plot([ROUNDING[0]] * len(r0),
                         [abs(r["decay_rate"] / r["exact_rate"] - 1) for r in r0], "kx", ms=6,
                         label=f"2D, {ROUNDING[0]} across at dt / limit = "
                         + ", ".join(f"{r['dt_over_limit']:g}" for r in r0) + ": float32 C")
        r = table["noise"]
        axes[2].errorbar(range(len(r["variance_over_prediction"])), r["variance_over_prediction"],
                         yerr=r["variance_error"], fmt="o", capsize=3, label=table["device"])
    lam = np.linspace(0, 6, 50)
    axes[1].semilogy(lam, np.exp(-lam), "k:", label="exp(-lambda t)")
    axes[0].set(xlabel="particles across", ylabel="error", title="held walls: the slowest mode and the profile")
    axes[0].legend(fontsize=6)
    axes[1].set(xlabel="lambda t", ylabel="mode amplitude / its start", title="the slowest mode between walls")
    axes[1].legend(fontsize=7)
    axes[2].axhline(1.0, color="k", lw=0.8)
    axes[2].set(xticks=range(4), xticklabels=["layer 1", "layer 2", "layer 3", "bulk"], ylim=(0.9, 1.1),
                ylabel="N_m <(C - C_w)^2> / (C_w (1 - C_w))", title="the variance next to held walls")
    axes[2].legend(fontsize=7)


def summary_solute_walls(table: dict) -> list:
    rows = []
    for dim in (2, 3):
        t = table[f"dirichlet_{dim}d"]
        ns = ", ".join(str(r["n_across"]) for r in t["runs"])
        rows.append((f"{dim}D channel, C held at both walls, {ns} across: the slowest mode's |lambda / (D pi^2 / L^2) "
                     "- 1|", ", ".join(f"{abs(r['decay_rate'] / r['exact_rate'] - 1):.1e}" for r in t["runs"])
                     + f" (order {t['rate_order']:.2f})", f"{RATE_BOUND:.0%}"))
        rows.append((f"{dim}D channel, held walls, {ns} across: relative L2 error of C at 6 decay times (the linear "
                     "profile); largest over the run", ", ".join(f"{r['l2_error'][-1]:.1e}" for r in t["runs"]) + "; "
                     + ", ".join(f"{max(r['l2_error']):.1e}" for r in t["runs"]) + f" (order "
                     f"{t['transient_order']:.2f})", f"{PROFILE_BOUND:.1%}; -"))
    r = table["neumann"]
    rows.append((f"2D channel, no flux at either wall, 20 across, {r['steps']} steps: |lambda / (D pi^2 / L^2) - 1|; "
                 "largest relative drift of sum m C", f"{abs(r['decay_rate'] / r['exact_rate'] - 1):.1e}; "
                 f"{r['solute_drift']:.1e}", f"{RATE_BOUND:.0%}; {SOLUTE_DRIFT_BOUND:g}"))
    r = table["mixed"]
    rows.append(("2D channel, C held at the bottom, no flux at the top: |lambda / (D pi^2 / (4 L^2)) - 1|",
                 f"{abs(r['decay_rate'] / r['exact_rate'] - 1):.1e}", f"{RATE_BOUND:.0%}"))
    r0 = table["rounding"]
    rows.append((f"2D held channel, {ROUNDING[0]} across, dt / its limit = " + ", ".join(f"{r['dt_over_limit']:g}"
                                                                                         for r in r0)
                 + ": lambda / exact - 1 (float32 C loses increments below its rounding: study, where it fails)",
                 ", ".join(f"{r['decay_rate'] / r['exact_rate'] - 1:+.1e}" for r in r0), f"{RATE_BOUND:.0%}"))
    r = table["noise"]
    rows.append(("2D, random flux between walls held at C_w = 0.3: N_m <(C - C_w)^2> / (C_w (1 - C_w)) in layers 1, "
                 "2, 3 and the bulk", ", ".join(f"{v:.3f} +- {e:.3f}" for v, e in zip(r["variance_over_prediction"],
                                                                                    r["variance_error"])),
                 f"1 within {VARIANCE_BOUND:.0%}"))
    return rows


def solute_modes(table: dict, device: str, log=print, seeds=(1, 2)):
    """The default solute_modes (three modes in a fluid at kB T) for ``seeds``; concentration_box
    at the same kB T (the flat S_cc)."""
    table["modes"] = []
    for seed in seeds:
        r = with_parameters(run_case("solute_modes", {"seed": seed}, device, log), MODES_PARAMS,
                            ("n_side", "dx", "diffusivity", "kT", "seed"))
        table["modes"].append(r)
        log(f"solute-modes, seed {seed}: rate / (D k^2) = {np.round(r['rate_over_d_k2'], 4)}, D_self / D = "
            f"{r['self_diffusion_over_d']:.2e}")
    r = run_case("concentration_box", {"kT": 4.11e-21}, device, log)
    table["s_cc"] = r
    log(f"solute-modes, S_cc at kB T: {[c['value'] for c in r['checks']]}")


def chart_solute_modes(tables: list, axes):
    for table in tables:
        for k, r in enumerate(table["modes"]):
            a = np.array(r["mode_amplitudes"])
            t = np.array(r["time"])
            for m, row in enumerate(a):
                axes[0].semilogy(t * 1e6, row, "o" if k == 0 else "x", ms=3, color=f"C{m}",
                                 label=f"m = {m + 1}, seed {k + 1}: rate / (D k^2) = {r['rate_over_d_k2'][m]:.3f}")
                if k == 0:
                    axes[0].semilogy(t * 1e6, row[0] * np.exp(-decay_rate(r, m) * (t - t[0])), "-", color=f"C{m}",
                                     lw=0.8)
        s = table["s_cc"]
        axes[1].plot(s["k"], s["s_cc_over_prediction"], "o", ms=3, label=f"{table['device']}, kB T = 4.11e-21 J")
    axes[0].set(xlabel="t [us]", ylabel="mode amplitude", title="concentration modes at kB T; lines exp(-D k^2 t)")
    axes[0].legend(fontsize=6)
    axes[1].axhline(1.0, color="k", lw=0.8)
    axes[1].set(xlabel="|k| [1/m]", ylabel="S_cc / (C0 (1 - C0) / N_m)", ylim=(0.7, 1.3),
                title="S_cc in the fluid at kB T")
    axes[1].legend(fontsize=7)


def decay_rate(result: dict, m: int) -> float:
    """D k^2 [1/s] of mode m + 1 of a solute_modes run."""
    p = result["parameters"]
    return p["diffusivity"] * (2 * math.pi * (m + 1) / (p["n_side"] * p["dx"])) ** 2


def summary_solute_modes(table: dict) -> list:
    rows = []
    for k, r in enumerate(table["modes"]):
        p = r["parameters"]
        rows.append((f"2D box of {p['n_side']}^2 at kB T = {p['kT']:g} J, seed {p['seed']}: the decay rate of C's modes "
                     f"m k1, m = 1, 2, 3, over D k^2 (D_self / D = {r['self_diffusion_over_d']:.1e}: D the comparison)",
                     ", ".join(f"{v:.4f}" for v in r["rate_over_d_k2"]), f"1 within {MODE_RATE_BOUND:.0%}"))
    s = table["s_cc"]
    rows.append(("concentration_box at kB T = 4.11e-21 J: |mean S_cc / prediction - 1| over the lower and upper "
                 "half of k; the solute's drift", "; ".join(f"{c['value']:.3g}" for c in s["checks"]),
                 "; ".join(f"{c['bound']:g}" for c in s["checks"])))
    return rows


WAVELENGTHS = (2.0, 4.0)  # the wave's length over L: k_x L = pi and pi / 2


def internal_waves(table: dict, device: str, log=print):
    """The default internal wave at each of WAVELENGTHS."""
    table["runs"] = []
    for wavelength in WAVELENGTHS:
        r = with_parameters(run_case("internal_waves", {"wavelength": wavelength}, device, log), WAVES_PARAMS,
                            ("n_across", "width", "nu", "diffusivity"))
        table["runs"].append(r)
        log(f"internal-waves, lambda_x = {wavelength:g} L: omega = {r['fit_omega']:.4g} +- {r['fit_omega_error']:.2g} "
            f"against {r['theory_omega']:.4g} 1/s; gamma = {r['fit_gamma']:.3g} against {r['theory_gamma']:.3g} 1/s")


def chart_internal_waves(tables: list, axes):
    for table in tables:
        for k, r in enumerate(table["runs"]):
            t = np.array(r["time"])
            a = np.array(r["mode_velocity"])
            axes[0].plot(t, a / abs(a[0]), "o", ms=3, color=f"C{k}",
                         label=f"k_x L = {r['theory_kx'] * r['parameters']['width']:.3g}: omega {r['fit_omega']:.4g}")
            axes[0].plot(t, -np.exp(-r["theory_gamma"] * t) * np.cos(r["theory_omega"] * t), "-", color=f"C{k}", lw=0.8,
                         label=f"theory: omega {r['theory_omega']:.4g}, gamma {r['theory_gamma']:.3g} 1/s")
    axes[0].set(xlabel="t [s]", ylabel="the mode's vertical velocity / its start",
                title="internal waves between held free-slip walls; lines: linear theory")
    axes[0].legend(fontsize=7)


def summary_internal_waves(table: dict) -> list:
    rows = []
    for r in table["runs"]:
        p = r["parameters"]
        rows.append((f"2D, {p['n_across']} across, N = {r['theory_N']:.3g} 1/s ({r['theory_N_over_nu_k2']:.3g} nu k^2), "
                     f"nu / D = {p['nu'] / p['diffusivity']:g}, k_x L = {r['theory_kx'] * p['width']:.3g}: omega fitted "
                     "against (N^2 k_x^2 / k^2 - ((nu - D) k^2 / 2)^2)^(1/2); gamma against (nu + D) k^2 / 2",
                     f"{r['fit_omega']:.4g} +- {r['fit_omega_error']:.2g} against {r['theory_omega']:.4g} 1/s "
                     f"({r['fit_omega'] / r['theory_omega'] - 1:+.2%}); {r['fit_gamma']:.3g} against "
                     f"{r['theory_gamma']:.3g} 1/s", f"{FREQUENCY_BOUND:.0%}; -"))
    return rows


register("solute-walls", solute_walls, chart_solute_walls, 3, summary_solute_walls)
register("solute-modes", solute_modes, chart_solute_modes, 2, summary_solute_modes)
register("internal-waves", internal_waves, chart_internal_waves, 1, summary_internal_waves)
