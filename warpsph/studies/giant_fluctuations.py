"""Giant fluctuations (the scene ``giant_fluctuations``), the study ``giant-fluctuations``: each
case a batched ensemble on one device, against the confined theory of the same walls
(warpsph.giant_fluctuations, computed, not fitted):

- g = 0 at Sc = 3 and 10 (D held, nu = Sc D): the spectrum's log-slope over q L = 6 ... 30, raw
  against the confined theory's and with the confinement's computed factor taken out against
  the bulk's -4; S_inf, the factor A of S_NE = A S_confined over the same modes, against
  kB T G^2 / (rho D (nu + D)); the two Schmidt numbers' ratio of S_inf against (nu_10 + D) /
  (nu_3 + D); each mode at q L <= 6 against the confined theory;
- Lambda L = 10 and 20 at Sc = 3: the roll-off Lambda of the confined theory that fits the
  spectrum best (with its factor A) against (g beta |G| / (nu D))^(1/4).
"""

from concurrent.futures import ProcessPoolExecutor
import math
import multiprocessing
import tempfile

import numpy as np
import warp as wp

from warpsph.giant_fluctuations import amplitude, confined_spectrum, fit_rolloff, log_slope
from warpsph.params import resolve
from warpsph.run import advance_runs
from warpsph.scenarios import get_scenario
from warpsph.scenarios.giant_fluctuations import fluid_properties
from warpsph.studies.registry import register

NO_CHECKPOINT = 10 ** 12  # steps between checkpoints: none (a batched ensemble's is a write of every member)
BAND = (6.0, 30.0)  # the q L of the slope and S_inf
LOW = 6.0  # q L at and below which each mode meets the confined theory
SLOPE_TOL, S_INF_TOL, RATIO_TOL, LOW_TOL, ROLLOFF_TOL = 0.3, 0.2, 0.15, 0.15, 0.2  # the bounds


def spectrum_row(p: dict, results: list) -> dict:
    """The spectrum of the runs' ``results`` (the scene's analyse) at parameters ``p``: the mean
    S_NE with its standard error from their scatter (one run: its own, from the theory's
    correlation time), the theories, and what the fits need."""
    first, f = results[0], fluid_properties(p)
    s_ne = np.array([r["s_ne"] for r in results])
    error = s_ne.std(axis=0, ddof=1) / math.sqrt(len(results)) if len(results) > 1 else np.asarray(first["s_error"])
    return {"members": len(results), "n_across": p["n_across"], "width": p["width"], "schmidt": p["schmidt"],
            "nu": f["nu"], "diffusivity": f["diffusivity"], "gradient": f["gradient"], "kT": p["kT"], "rho": p["rho0"],
            "g_beta": f["g_beta"], "qL": np.asarray(first["qL"]).tolist(), "s_ne": s_ne.mean(axis=0).tolist(),
            "s_ne_error": error.tolist(), "theory": np.asarray(first["theory"]).tolist(),
            "bulk": np.asarray(first["bulk"]).tolist(), "s_inf": float(first["s_inf"]), "s_eq": float(first["s_eq"]),
            "rolloff_l": float(first["rolloff_l"]), "ne_over_eq": np.asarray(first["ne_over_eq"]).tolist()}


def ensemble(over: dict, members: int, device: str) -> dict:
    """``members`` batched runs of the scene at ``over``: their spectrum_row and the cost."""
    scene = get_scenario("giant_fluctuations")
    with tempfile.TemporaryDirectory() as tmp:
        runs = advance_runs(scene, over, list(range(1, members + 1)), out_dir=tmp, device=device,
                            checkpoint_every=NO_CHECKPOINT, quiet=True, log=lambda *_: None)
    particles = len(runs[0].final["x"])
    return {"overrides": over, **spectrum_row(resolve(scene.params, over), [r.results for r in runs]),
            "steps": runs[0].steps, "particles": particles, "wall_s": runs[0].wall_time,
            "ns_per_particle_step": 1e9 * runs[0].wall_time / (runs[0].steps * particles * members)}


def fits_without_gravity(row: dict) -> dict:
    """The slopes, S_inf's factor and the low modes' ratios of a g = 0 case (in place, and returned)."""
    ql, s, e = np.array(row["qL"]), np.array(row["s_ne"]), np.array(row["s_ne_error"])
    theory, bulk = np.array(row["theory"]), np.array(row["bulk"])
    band = (ql >= BAND[0]) & (ql <= BAND[1])
    row["slope"], row["slope_error"] = log_slope(ql[band], s[band], e[band])
    row["slope_theory"], _ = log_slope(ql[band], theory[band], e[band])
    factor = theory / bulk  # the confinement's computed factor
    row["slope_bulk"], row["slope_bulk_error"] = log_slope(ql[band], s[band] / factor[band], e[band] / factor[band])
    row["s_inf_factor"], row["s_inf_factor_error"] = amplitude(s[band], e[band], theory[band])
    low = ql <= LOW
    row["low_ratio"], row["low_ratio_error"] = (s[low] / theory[low]).tolist(), (e[low] / theory[low]).tolist()
    return row


def fits_with_gravity(row: dict) -> dict:
    """The fitted roll-off Lambda L and factor A of a case with gravity (in place, and returned)."""
    ql, s, e = np.array(row["qL"]), np.array(row["s_ne"]), np.array(row["s_ne_error"])
    width, nu, d, gradient = row["width"], row["nu"], row["diffusivity"], row["gradient"]

    def confined(qls, lam):  # the theory at roll-off lam [1/m]: g beta = lam^4 nu D / |G|
        return confined_spectrum(qls / width, width=width, kT=row["kT"], gradient=gradient, rho=row["rho"], nu=nu,
                                 diffusivity=d, g_beta=lam ** 4 * nu * d / abs(gradient), cells=64)

    fit = fit_rolloff(ql, s, e, confined, row["rolloff_l"] / width, points=33)
    row.update({"rolloff_fit_l": fit["rolloff"] * width, "rolloff_fit_l_error": fit["rolloff_error"] * width,
                "amplitude": fit["amplitude"], "chi2": fit["chi2"], "at_edge": fit["at_edge"]})
    return row


def case(label: str, over: dict, members: int, device: str) -> dict:
    """One case: its ensemble and its fits."""
    row = ensemble(over, members, device)
    row["label"] = label
    return (fits_with_gravity if row["g_beta"] > 0 else fits_without_gravity)(row)


def quiet_warp():
    wp.config.quiet = True


def giant_fluctuations(table: dict, device: str, log=print, members: int = 32, n_across: int = 32,
                       gap_times: float = 5.0, gravity_gap_times: float = 3.0, frames: int = 100):
    """g = 0 at Sc = 3 and 10 over ``gap_times``, and Sc = 3 with gravity at Lambda L = 10 and 20
    over ``gravity_gap_times`` (gravity damps the slow modes: they settle within a gap time), each
    case ``members`` batched members in a process of its own, the four side by side on the device
    (a batched step of this scene is bound by the host's launches: docs/giant-fluctuations.md)."""
    base = {"n_across": n_across, "width": 1e-6 * n_across, "frames": frames, "modes": round(19 * n_across / 32)}
    # from the linear profile the slowest mode's variance settles as 1 - exp(-2 t / tau), tau = 0.8 gap times
    settled = {"gap_times": gap_times, "equilibrate": min(0.9, 1.6 / gap_times)}
    cases = [("g = 0, Sc = 3", {**base, **settled, "schmidt": 3.0}),
             ("g = 0, Sc = 10", {**base, **settled, "schmidt": 10.0})]
    cases += [(f"Lambda L = {lam:g}", {**base, "gap_times": gravity_gap_times, "schmidt": 3.0, "lambda_l": lam})
              for lam in (10.0, 20.0)]
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(len(cases), mp_context=spawn, initializer=quiet_warp) as pool:
        futures = [pool.submit(case, label, over, members, device) for label, over in cases]
        table["cases"] = [f.result() for f in futures]
    table["side_by_side"] = len(cases)
    for row in table["cases"]:
        ratio = np.round(np.array(row["s_ne"]) / row["theory"], 3)
        log(f"giant-fluctuations, {row['label']}: S_NE / S_confined = {ratio}; {row['wall_s']:.0f} s, "
            f"{row['ns_per_particle_step']:.3g} ns per particle-step")
    sc3, sc10 = table["cases"][:2]
    table["s_inf_ratio"] = sc3["s_inf_factor"] * sc3["s_inf"] / (sc10["s_inf_factor"] * sc10["s_inf"])
    table["s_inf_ratio_error"] = table["s_inf_ratio"] * math.hypot(sc3["s_inf_factor_error"] / sc3["s_inf_factor"],
                                                                   sc10["s_inf_factor_error"] / sc10["s_inf_factor"])
    table["s_inf_ratio_theory"] = sc3["s_inf"] / sc10["s_inf"]  # D (nu + D) of Sc = 10 over Sc = 3's


def chart_giant_fluctuations(tables: list, axes):
    """Left: S_NE / (S_inf L^4) against q L, points SPH, lines the confined theory, dotted the bulk's.
    Right: S_NE / S_confined, the issue's bounds shaded."""
    ticks = [2, 3, 5, 10, 20, 30]
    for table in tables:
        for k, row in enumerate(table["cases"]):
            ql, theory = np.array(row["qL"]), np.array(row["theory"])
            scale = 1 / (row["s_inf"] * row["width"] ** 4)
            s, e = np.array(row["s_ne"]), np.array(row["s_ne_error"])
            label = f"{row['label']} ({table['device']}, {row['n_across']} across, {row['members']} members)"
            axes[0].errorbar(ql, s * scale, yerr=e * scale, fmt="o", ms=3, color=f"C{k}", capsize=2, label=label)
            axes[0].plot(ql, theory * scale, "-", color=f"C{k}", lw=0.8)
            axes[0].plot(ql, np.array(row["bulk"]) * scale, ":", color=f"C{k}", lw=0.8)
            axes[1].errorbar(ql * (1 + 0.01 * k), s / theory, yerr=e / theory, fmt="o", ms=3, color=f"C{k}",
                             capsize=2, label=label)
    axes[0].set(xscale="log", yscale="log", xlabel="q L", ylabel="S_NE / (S_inf L^4)",
                title="SPH (points), confined theory (lines), bulk (dotted)")
    axes[1].axhspan(1 - LOW_TOL, 1 + LOW_TOL, color="0.9", zorder=0)
    axes[1].axhline(1.0, color="k", lw=0.6)
    axes[1].set(xscale="log", xlabel="q L", ylabel="S_NE / S_confined",
                title="SPH / confined theory (+-15% shaded)")
    for ax in axes:
        ax.set_xticks(ticks, [str(t) for t in ticks])
        ax.minorticks_off()
    axes[0].legend(fontsize=7)


def summary_giant_fluctuations(table: dict) -> list:
    rows = []
    for row in table["cases"]:
        head = f"2D gap of {row['n_across']} across, {row['label']}, {row['members']} members"
        if "rolloff_fit_l" in row:
            rows.append((f"{head}: the fitted roll-off Lambda L (its factor A)",
                         f"{row['rolloff_fit_l']:.2f} +- {row['rolloff_fit_l_error']:.2f} ({row['amplitude']:.2f})",
                         f"{row['rolloff_l']:.3g} +- {ROLLOFF_TOL:.0%}"))
            continue
        low = ", ".join(f"{q:.3g}" for q in row["qL"][:len(row["low_ratio"])])
        rows += [(f"{head}: log-slope of S_NE over q L = 6 ... 30, measured (the confined theory's)",
                  f"{row['slope']:.2f} +- {row['slope_error']:.2f} ({row['slope_theory']:.2f})",
                  f"the theory's +- {SLOPE_TOL}"),
                 (f"{head}: the log-slope with the confinement's computed factor taken out",
                  f"{row['slope_bulk']:.2f} +- {row['slope_bulk_error']:.2f}", f"-4 +- {SLOPE_TOL}"),
                 (f"{head}: S_inf / (kB T G^2 / (rho D (nu + D))) over q L = 6 ... 30",
                  f"{row['s_inf_factor']:.3f} +- {row['s_inf_factor_error']:.3f}", f"1 +- {S_INF_TOL}"),
                 (f"{head}: S_NE / S_confined at q L = {low}",
                  ", ".join(f"{r:.2f} +- {e:.2f}" for r, e in zip(row["low_ratio"], row["low_ratio_error"])),
                  f"1 +- {LOW_TOL}")]
    rows.append(("2D gap, g = 0: S_inf(Sc = 3) / S_inf(Sc = 10), measured (D (nu + D)'s)",
                 f"{table['s_inf_ratio']:.3f} +- {table['s_inf_ratio_error']:.3f} ({table['s_inf_ratio_theory']:.3f})",
                 f"+-{RATIO_TOL:.0%}"))
    if table["device"] != "cpu":  # absolute times from a GPU only
        rows.append((f"cost: {table['cases'][0]['members']} members per launch, {table['side_by_side']} ensembles side "
                     "by side on the device: ns per particle-step; GPU minutes per spectrum (the study's wall time over "
                     "its spectra)", ", ".join(f"{r['ns_per_particle_step']:.3g}" for r in table["cases"])
                     + f"; {table['wall_s'] / 60 / len(table['cases']):.2f}", "-"))
    return rows


register("giant-fluctuations", giant_fluctuations, chart_giant_fluctuations, 2, summary_giant_fluctuations)
