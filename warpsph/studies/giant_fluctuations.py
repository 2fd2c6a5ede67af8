"""Giant fluctuations (the scene ``giant_fluctuations``): the nonequilibrium spectrum of the gap-averaged
concentration at g = 0 for two Schmidt numbers and with gravity at two roll-offs Lambda L, each a
batched ensemble on one device, against the confined theory of the same walls and the bulk's
S_inf / (q^4 + Lambda^4)."""

import math
import tempfile

import numpy as np

from warpsph.params import resolve
from warpsph.run import advance_runs
from warpsph.scenarios import get_scenario
from warpsph.studies.registry import register

NO_CHECKPOINT = 10 ** 12  # steps between checkpoints: none (a batched ensemble's is a write of every member)
CASES = (("g = 0, Sc = 3", {"schmidt": 3.0}), ("g = 0, Sc = 10", {"schmidt": 10.0}),
         ("Lambda L = 10", {"schmidt": 3.0, "lambda_l": 10.0}), ("Lambda L = 20", {"schmidt": 3.0, "lambda_l": 20.0}))


def ensemble(over: dict, members: int, device: str) -> dict:
    """``members`` batched runs of ``over``: the mean of S_NE / S_confined over members with its
    standard error from their scatter, and the spectra."""
    scene = get_scenario("giant_fluctuations")
    p = resolve(scene.params, over)
    with tempfile.TemporaryDirectory() as tmp:
        runs = advance_runs(scene, over, list(range(1, members + 1)), out_dir=tmp, device=device,
                            checkpoint_every=NO_CHECKPOINT, quiet=True, log=lambda *_: None)
    first = runs[0].results
    ratio = np.array([r.results["ratio"] for r in runs])
    s_ne = np.array([r.results["s_ne"] for r in runs])
    particles = len(runs[0].final["x"])
    return {"overrides": over, "members": members, "qL": np.asarray(first["qL"]).tolist(),
            "ratio": ratio.mean(axis=0).tolist(), "ratio_error": (ratio.std(axis=0, ddof=1) / math.sqrt(members)).tolist(),
            "s_ne": s_ne.mean(axis=0).tolist(), "s_ne_error": (s_ne.std(axis=0, ddof=1) / math.sqrt(members)).tolist(),
            "theory": np.asarray(first["theory"]).tolist(), "bulk": np.asarray(first["bulk"]).tolist(),
            "s_inf": float(first["s_inf"]), "s_eq": float(first["s_eq"]), "rolloff_l": float(first["rolloff_l"]),
            "ne_over_eq": np.asarray(first["ne_over_eq"]).tolist(), "steps": runs[0].steps, "particles": particles,
            "wall_s": runs[0].wall_time, "width": p["width"],
            "ns_per_particle_step": 1e9 * runs[0].wall_time / (runs[0].steps * particles * members)}


def giant_fluctuations(table: dict, device: str, log=print, members: int = 64, n_across: int = 16, frames: int = 2000,
                       steps_per_frame: int = 20):
    """Each of CASES with ``members`` members of ``frames`` frames ``steps_per_frame`` steps apart."""
    table["cases"] = []
    for label, over in CASES:
        row = ensemble({**over, "n_across": n_across, "width": 1e-6 * n_across, "frames": frames,
                        "steps_per_frame": steps_per_frame}, members, device)
        row["label"] = label
        table["cases"].append(row)
        log(f"giant-fluctuations, {label}: S_NE / S_confined = {np.round(row['ratio'], 3)} +- "
            f"{np.round(row['ratio_error'], 3)}; {row['wall_s']:.0f} s, {row['ns_per_particle_step']:.3g} ns per "
            "particle-step")


def chart_giant_fluctuations(tables: list, axes):
    for table in tables:
        for k, row in enumerate(table["cases"]):
            ql = np.array(row["qL"])
            axes[0].errorbar(ql, np.array(row["s_ne"]) / row["s_inf"] / row["width"] ** 4,
                             yerr=np.array(row["s_ne_error"]) / row["s_inf"] / row["width"] ** 4, fmt="o", ms=3,
                             color=f"C{k}", capsize=2, label=f"{row['label']} ({table['device']}, {row['members']} members)")
            axes[0].plot(ql, np.array(row["theory"]) / row["s_inf"] / row["width"] ** 4, "-", color=f"C{k}", lw=0.8)
            axes[0].plot(ql, np.array(row["bulk"]) / row["s_inf"] / row["width"] ** 4, ":", color=f"C{k}", lw=0.8)
    axes[0].set(xscale="log", yscale="log", xlabel="q L", ylabel="S_NE / (S_inf L^4)",
                title="giant fluctuations: points SPH, lines the confined theory, dotted the bulk")
    axes[0].legend(fontsize=7)


def summary_giant_fluctuations(table: dict) -> list:
    rows = []
    for row in table["cases"]:
        ratio, error = np.array(row["ratio"]), np.array(row["ratio_error"])
        rows.append((f"2D gap, {row['label']}, {row['members']} members: S_NE / S_confined at q L = "
                     f"{row['qL'][0]:.3g} ... {row['qL'][-1]:.3g} (mean over the modes)",
                     f"{ratio.mean():.3f} +- {np.sqrt(np.sum(error ** 2)) / len(error):.3f}", "-"))
    return rows


register("giant-fluctuations", giant_fluctuations, chart_giant_fluctuations, 1, summary_giant_fluctuations)
