"""Capillary waves at kB T against equipartition, <|h_q|^2> = kB T / (L^(d-1) (sigma q^2 + Delta rho
g)), at three gravity numbers (the scene ``capillary_waves``), sigma the Kirkwood-Buff tension of the
slab at the same kB T; the members of each run batched on one device."""

from functools import partial
import json
import math
import os
import tempfile

import numpy as np
import warp as wp

from warpsph.bench import GRAPH, SLAB_3DX, time_warpsph
from warpsph.params import resolve
from warpsph.run import advance_runs
from warpsph.scenarios import get_scenario
from warpsph.scenarios.capillary_waves import MEAN_BOUND, MODE_BOUND, gravity_of, mode_theory
from warpsph.scenarios.multiphase import pair_energy
from warpsph.studies.interfaces import thermal_slab_overrides
from warpsph.studies.registry import register, run_case, work_folder
from warpsph.terms.random_stress import RandomStress

DENSITY_RATIO = {0.0: 1.0, 0.5: 0.5, -0.5: 2.0}  # rho_b / rho_a (fluid b above) of each gravity number
NO_CHECKPOINT = 10 ** 12  # steps between checkpoints: none
SAMPLES_BOUND = 1000  # independent samples of the slowest mode, members and time together (issue 44)


def combine(members: list, p: dict, sigma_kb: float) -> dict:
    """The members' R_q at the prescribed sigma taken to sigma_KB; the mean over members and its
    standard error from their scatter; the independent samples of the slowest shell (each member's
    frames over twice its autocorrelation time)."""
    q = np.asarray(members[0]["q"])
    delta_rho_g = p["rho0"] * (1 - p["density_ratio"]) * gravity_of(p)
    to_kb = (sigma_kb * q ** 2 + delta_rho_g) / (p["sigma"] * q ** 2 + delta_rho_g)
    means = np.array([np.asarray(m["ratio"]) for m in members]) * to_kb
    count = len(members)
    mean_ratio = float(np.mean(means))
    return {"q": q.tolist(), "ratio": means.mean(axis=0).tolist(),
            "ratio_error": (means.std(axis=0, ddof=1) / math.sqrt(count)).tolist(),
            "mean_ratio": mean_ratio, "mean_ratio_error": float(means.mean(axis=1).std(ddof=1) / math.sqrt(count)),
            "theory": mode_theory(p, q, sigma_kb).tolist(), "sigma_kb": sigma_kb, "delta_rho_g": delta_rho_g,
            "kT": p["kT"], "side": p["n_x"] * p["dx"], "dim": p["dim"],
            "correlation_frames": float(np.mean([m["correlation_frames"][0] for m in members])),
            "independent_samples": float(sum(len(m["ratio_series"]) / (2 * m["correlation_frames"][0])
                                             for m in members)),
            "frames_per_member": len(members[0]["ratio_series"]), "members": count}


def ensemble(scene, over: dict, members: int, device: str, sigma_ratio: float) -> dict:
    """One gravity number's row: ``members`` batched runs of ``over`` combined; under ``--work`` kept
    there as JSON and read back by a study run again with the same parameters (so that the study
    can be finished over several calls of a time-limited machine)."""
    kept = os.path.join(work_folder(), f"G_{over['G']:g}.json") if work_folder() else None
    if kept and os.path.exists(kept):
        with open(kept) as f:
            row = json.load(f)
        if row["overrides"] == json.loads(json.dumps(over)) and row["members"] == members:
            return row
    p = resolve(scene.params, over)
    with tempfile.TemporaryDirectory() as tmp:
        # a batched ensemble (run_batch) without checkpoints: each is a write of every member
        runs = advance_runs(scene, over, list(range(1, members + 1)), out_dir=tmp, device=device,
                            checkpoint_every=NO_CHECKPOINT, quiet=True, log=lambda *_: None)
    particles = len(runs[0].final["x"])
    row = combine([r.results for r in runs], p, sigma_ratio * p["sigma"])
    row.update(G=over["G"], density_ratio=over["density_ratio"], gravity=gravity_of(p), overrides=over,
               steps=runs[0].steps, particles=particles, wall_s=runs[0].wall_time,
               ns_per_particle_step=1e9 * runs[0].wall_time / (runs[0].steps * particles * members))
    if kept:
        os.makedirs(os.path.dirname(kept), exist_ok=True)
        with open(kept + ".part", "w") as f:
            json.dump(row, f)
        os.replace(kept + ".part", kept)
    return row


def capillary_waves(table: dict, device: str, log=print, dim: int = 2, n_x: int = 96, n_y: int = 36,
                    members: int = 64, gravity_numbers: tuple = (0.0, 0.5, -0.5), kT_over_n_eps: float = 0.05,
                    nu: float = 4.33e-7, warm_up: float = 0.15, interval: float = 0.01, frames: int = 120,
                    slab_frames: int = 400):
    """R_q of each gravity number's ``members`` batched runs (``frames`` frames ``interval`` s apart
    after ``warm_up`` s), the slab's Kirkwood-Buff sigma at the same kB T = kT_over_n_eps n eps,
    and the time per particle-step against noise+two-phase+graph in the same process.

    The cost of N independent samples of the slowest mode is N 2 tau (particles / dt): its
    correlation time tau grows as L^(3/2) (omega0^2 = sigma q^3 / (rho_a + rho_b)) and the
    particles as L, so the box is the smallest with three modes of q h_int < 1 in 2D (96
    spacings; 256 spacings 64 deep would cost about 20 times as much), each layer 18 spacings deep (n_y >= 33
    holds the height's band), and nu damps its smallest mode about critically
    (2 nu q^2 ~ omega0), which makes tau shortest."""
    scene = get_scenario("capillary_waves")
    base = {"dim": dim, "n_x": n_x, "n_y": n_y, "nu": nu}
    base["kT"] = kT_over_n_eps * pair_energy(resolve(scene.params, base))
    slab = run_case("slab", thermal_slab_overrides(dim, 24, 48, slab_frames, kT_over_n_eps), device, log)
    sigma_ratio = slab["mean_sigma_over_prescribed"]
    table["slab"] = {k: slab[k] for k in ("kT_over_n_eps", "mean_sigma_over_prescribed", "sigma_error", "wall_s")}
    log(f"capillary-waves: slab sigma_KB / sigma = {sigma_ratio:.4f} +- {slab['sigma_error']:.4f} at kB T / (n eps) "
        f"= {slab['kT_over_n_eps']:.3g}")
    t_out = ",".join(f"{warm_up + k * interval:.7g}" for k in range(frames + 1))
    particles = 0
    for G in gravity_numbers:
        over = {**base, "G": G, "density_ratio": DENSITY_RATIO[G], "t_out": t_out}
        row = ensemble(scene, over, members, device, sigma_ratio)
        particles = row["particles"]
        table.setdefault("runs", []).append(row)
        log(f"capillary-waves G = {G:g}: R_q = {np.round(row['ratio'], 3).tolist()} +- "
            f"{np.round(row['ratio_error'], 3).tolist()}; mean {row['mean_ratio']:.4f} +- "
            f"{row['mean_ratio_error']:.4f}; "
            f"{row['independent_samples']:.0f} samples; {row['wall_s']:.0f} s")
    reference = time_warpsph(members * particles, dim=dim, device=wp.get_device(device), steps=200, options=GRAPH,
                             scenario="slab", overrides=SLAB_3DX, terms=(RandomStress(kT=4.11e-21),))
    table["reference"] = {"variant": "noise+two-phase+graph", "particles": reference["particles"],
                          "ns_per_particle_step": 1e9 * reference["s_per_step"] / reference["particles"]}


def chart_capillary_waves(tables: list, axes):
    spectrum, ratio = axes
    for table in tables:
        for run, colour in zip(table["runs"], ("C0", "C1", "C2")):
            q, r, e = (np.asarray(run[k]) for k in ("q", "ratio", "ratio_error"))
            theory = np.asarray(run["theory"])
            label = f"G = {run['G']:g} (rho_top / rho_bottom = {run['density_ratio']:g}), {table['device']}"
            spectrum.errorbar(q, r * theory, yerr=e * theory, fmt="o", color=colour, label=label)
            grid = np.geomspace(q.min(), q.max(), 50)
            spectrum.plot(grid, run["kT"] / (run["side"] ** (run["dim"] - 1) * (run["sigma_kb"] * grid ** 2
                                                                                 + run["delta_rho_g"])), "-",
                          color=colour)
            ratio.errorbar(q * (1 + 0.01 * run["G"]), r, yerr=e, fmt="o", color=colour, label=label)
    spectrum.set(xscale="log", yscale="log", xlabel="q [1/m]", ylabel="<|h_q|^2> [m^2]")
    spectrum.set_title("spectrum; lines kB T / (L (sigma q^2 + Delta rho g))", fontsize=9)
    ratio.axhline(1.0, color="k", lw=0.8)
    ratio.set(xscale="log", xlabel="q [1/m]", ylabel="<|h_q|^2> L (sigma q^2 + Delta rho g) / kB T")
    ratio.set_title("each mode against equipartition (sigma: Kirkwood-Buff, same kB T)", fontsize=9)
    spectrum.legend(fontsize=7)


def summary_capillary_waves(table: dict) -> list:
    rows = []
    reference = table["reference"]["ns_per_particle_step"]
    for run in table["runs"]:
        r, e = np.asarray(run["ratio"]), np.asarray(run["ratio_error"])
        what = (f"capillary waves, {run['dim']}D, G = {run['G']:g}, {len(r)} {'modes' if run['dim'] == 2 else 'shells'} "
                f"with q h_int < 1, {run['members']} members")
        rows.append((f"{what}: independent samples of the smallest mode", f"{run['independent_samples']:.0f}",
                     f"at least {SAMPLES_BOUND}" if run["dim"] == 2 else "-"))
        rows.append((f"{what}: largest |R_q - 1| / standard error", f"{np.max(np.abs(r - 1) / e):.2f}",
                     f"{MODE_BOUND:g}"))
        rows.append((f"{what}: |mean R_q - 1| (+- {run['mean_ratio_error']:.3f})", f"{abs(run['mean_ratio'] - 1):.4f}",
                     f"{MEAN_BOUND:g}"))
        rows.append((f"{what}: time per particle-step / noise+two-phase+graph's {reference:.2f} ns (same process; "
                     f"the spectrum's run {run['wall_s']:.0f} s, frames and their analysis included)",
                     f"{run['ns_per_particle_step'] / reference:.2f}", "-"))
    return rows


register("capillary-waves", capillary_waves, chart_capillary_waves, 2, summary_capillary_waves)
# 3D at G = 0: a box of 48 x 48 (two shells of |q| with q h_int < 1), nu critical for its smallest mode
register("capillary-waves-3d", partial(capillary_waves, dim=3, n_x=48, gravity_numbers=(0.0,), members=16,
                                       nu=3.06e-7, warm_up=0.05, interval=0.0025, frames=40),
         chart_capillary_waves, 2, summary_capillary_waves)
