"""Validation studies of the Taylor-Green vortex at moderate Reynolds number: in 2D the mode's
decay and the velocity error with and without each regularisation term, the error against
resolution, Re = 1000, the largest stable time step of each, and PySPH's own example beside it;
in 3D (a GPU's) the dissipation rate at Re = 1600 against the spectral DNS's peak."""

import json
import os
import subprocess
import sys
import tempfile

import numpy as np

from warpsph.analytic import taylor_green_seeded
from warpsph.measure import convergence_order
from warpsph.run import solver_for
from warpsph.scenarios.taylor_green import mode_amplitude
from warpsph.solver import InstabilityError
from warpsph.studies.registry import register, run_case

# the kernel and start of the regularised runs: Wendland C2 with support 4.5 dx (h = 2.25 dx, the
# smallest L2 error of the taylor-green-smoothing study; delta+-SPH takes 4 dx), and the lattice
# displaced by up to 0.05 dx (scenarios.taylor_green: a perfect lattice keeps its symmetry in the
# strain flow, and shifting cannot act on it until it breaks up)
SETTING = {"kernel": "wendland_c2", "h_over_dx": 2.25, "perturb": 0.05}
VARIANTS = {"plain, quintic h = dx": {"method": "wcsph", "kernel": "quintic", "h_over_dx": 1.0, "perturb": 0.0},
            "plain": {**SETTING, "method": "wcsph"},
            "shifting": {**SETTING, "method": "shifting", "shifting": 1.5},
            "transport": {**SETTING, "method": "transport", "transport": 1.0},
            "shifting+delta": {**SETTING, "method": "shifting", "shifting": 1.5, "density": "continuity", "delta": 0.1},
            # support 6 dx: at Re = 1000 the box's shear modes take half the error of the 4.5 dx support
            # from the particles (50 across at 0.1 T: 2.9e-3 against 5.8e-3 of the vortex)
            "shifting, h = 3 dx": {**SETTING, "h_over_dx": 3.0, "method": "shifting", "shifting": 1.5}}


def decay_run(overrides: dict, device: str, log=lambda *_: None) -> dict:
    """A taylor_green run (``run_case``: kept and continued under ``--work``): its results as
    lists, its wall time [s], or the fault that stopped it."""
    try:
        return run_case("taylor_green", overrides, device, log)
    except InstabilityError as e:
        return {"fault": str(e).split(";")[0]}


def taylor_green_2d(table: dict, device: str, log=print, Re: float = 100.0, n_side: int = 50, outputs: int = 20,
                    resolutions=(25, 50, 100), refined: str = "shifting"):
    """Each variant (VARIANTS) at ``n_side`` across to t = T, ``outputs`` frames; then ``refined``
    at ``resolutions``."""
    base = {"Re": Re, "t_end": 1.0, "outputs": outputs}
    for name, terms in VARIANTS.items():
        r = table.setdefault("variants", {})[name] = decay_run({**base, "n_side": n_side, **terms}, device)
        log(f"{name}: " + (r["fault"] if "fault" in r else f"amplitude {r['amplitude'][-1]:.4f}, "
                           f"L2 {r['l2_error'][-1]:.4f} at T ({r['wall_s']:.0f} s)"))
    for n in resolutions:
        r = table.setdefault("resolutions", {})[str(n)] = decay_run({**base, "n_side": n, **VARIANTS[refined]}, device)
        log(f"{refined} at {n} across: amplitude {r['amplitude'][-1]:.4f}, L2 {r['l2_error'][-1]:.4f} at T")


def summary_taylor_green_2d(table: dict) -> list:
    p = table["parameters"]
    rows = []
    for name, r in table["variants"].items():
        if "fault" in r:
            rows.append((f"Taylor-Green 2D, Re = {p['Re']:g}, {p['n_side']} across, {name}", r["fault"],
                         "amplitude within 1% of exact to T, L2 below 3%"))
            continue
        worst = max_error(r["amplitude"])
        rows.append((f"Taylor-Green 2D, Re = {p['Re']:g}, {p['n_side']} across, {name}: largest amplitude error and "
                     f"L2 error of the {len(r['time']) - 1} outputs to T",
                     f"{100 * worst:.1f}%; {100 * max(r['l2_error']):.1f}%", "1%; 3%"))
    ns = [int(n) for n in table["resolutions"]]
    errors = [table["resolutions"][str(n)]["l2_error"][-1] for n in ns]
    rows.append((f"Taylor-Green 2D, {p['refined']}: L2 error at T at {' / '.join(map(str, ns))} across; order",
                 " / ".join(f"{100 * e:.1f}%" for e in errors) + f"; {convergence_order(ns, errors):.2f}",
                 "falls with resolution"))
    return rows


def chart_taylor_green_2d(tables: list, axes):
    """Amplitude, L2 error and resolution from the last file; accuracy against wall-clock time
    from every device's file."""
    t = tables[-1]
    p = t["parameters"]
    for name, r in t["variants"].items():
        if "fault" in r:
            continue
        axes[0].plot(r["time"], r["amplitude"], "o-", ms=3, label=name)
        axes[1].semilogy(r["time"][1:], r["l2_error"][1:], "o-", ms=3, label=name)
    axes[0].axhspan(0.99, 1.01, color="0.85", label="1% band")
    axes[0].set(xlabel="t / T", ylabel="mode amplitude / exact", title=f"Taylor-Green 2D, Re = {p['Re']:g}, "
                f"{p['n_side']} across")
    axes[1].axhline(0.03, color="k", ls=":", label="3%")
    axes[1].set(xlabel="t / T", ylabel="L2 velocity error", title="error against the exact field")
    ns = [int(n) for n in t["resolutions"]]
    errors = [t["resolutions"][str(n)]["l2_error"][-1] for n in ns]
    axes[2].loglog(ns, errors, "o-", label=f"{p['refined']} (order {convergence_order(ns, errors):.2f})")
    axes[2].loglog(ns, [errors[0] * (ns[0] / n) ** 2 for n in ns], "k:", label="order 2")
    axes[2].set(xlabel="particles across", ylabel="L2 error at T", title="against resolution")
    colour = {name: f"C{k}" for k, name in enumerate(t["variants"])}  # as in the first two panels
    for t, marker in zip(tables, "os^v"):  # every device's file on the same axes
        rows = [t["resolutions"][str(n)] for n in sorted(int(n) for n in t["resolutions"])]
        refined = t["parameters"]["refined"]
        axes[3].loglog([r["wall_s"] for r in rows], [r["l2_error"][-1] for r in rows], marker + "-",
                       color=colour.get(refined, "k"),
                       label=f"{t['device_name']}: {refined}, {' / '.join(sorted(t['resolutions'], key=int))} across")
        for name, r in t["variants"].items():
            if "fault" not in r:
                axes[3].loglog([r["wall_s"]], [r["l2_error"][-1]], marker, color=colour.get(name, "k"), mfc="none",
                               label=f"{t['device_name']}: {name}, {t['parameters']['n_side']} across")
    axes[3].axhline(0.03, color="k", ls=":")
    axes[3].set(xlabel="wall-clock time to T [s]", ylabel="L2 error at T", title="accuracy against speed")
    for ax in axes:
        ax.legend(fontsize=7)


def stable_to_end(overrides: dict, factor: float, device: str, samples: int = 5) -> dict:
    """A taylor_green run to its t_end at ``factor`` x the acoustic limit (beyond what ``run``
    allows): the largest amplitude error of ``samples`` evenly spaced checks, or the fault."""
    solver, p, setup = solver_for("taylor_green", overrides, device)
    dt = factor * setup.model.dt_limits()["acoustic CFL"]
    steps = int(np.ceil(setup.t_out[-1] / dt))
    solver.initialise(dt)
    error, step = 0.0, 0
    try:
        for k in range(1, samples + 1):
            count = k * steps // samples - step
            solver.advance(dt, step, count)
            step += count
            solver.check()
            host = solver.state.to_numpy(["x", "v"])
            amplitude = mode_amplitude(host["x"].astype(np.float64), host["v"].astype(np.float64), p, step * dt)
            error = max(error, abs(amplitude - 1))
    except InstabilityError as e:
        return {"dt": dt, "fault": str(e), "amplitude_error": None}
    return {"dt": dt, "fault": "", "amplitude_error": error}


def taylor_green_stability(table: dict, device: str, log=print, Re: float = 100.0, n_side: int = 50,
                           factors=(1.0, 2.0, 3.0, 4.0, 6.0), tolerance: float = 0.05):
    """For each variant, runs to T at time steps of ``factors`` x the acoustic limit 0.25 h / (c + U):
    stable if it reaches T with no fault and the mode amplitude within ``tolerance`` of exact."""
    for name, terms in VARIANTS.items():
        rows = table.setdefault("variants", {}).setdefault(name, [])
        for f in factors:
            r = stable_to_end({"Re": Re, "n_side": n_side, "t_end": 1.0, **terms}, f, device)
            rows.append({"factor": f, **r, "stable": r["amplitude_error"] is not None
                         and r["amplitude_error"] < tolerance})
            log(f"{name} at {f:g} x the acoustic limit: "
                + (r["fault"] if r["fault"] else f"amplitude error {r['amplitude_error']:.3f}"))


def summary_taylor_green_stability(table: dict) -> list:
    rows = []
    for name, runs in table["variants"].items():
        stable = [r["factor"] for r in runs if r["stable"]]
        running = [r["factor"] for r in runs if not r["fault"]]
        rows.append((f"Taylor-Green 2D, Re = {table['parameters']['Re']:g}, {name}: largest stable dt / acoustic "
                     "limit (largest without a fault)", (f"{max(stable):g}" if stable else "none")
                     + (f" ({max(running):g})" if running else ""), "reaches T, amplitude error < 5%"))
    return rows


def chart_taylor_green_stability(tables: list, axes):
    (ax,) = axes
    t = tables[-1]
    for k, (name, runs) in enumerate(t["variants"].items()):
        for r in runs:
            marker = "o" if r["stable"] else ("x" if r["fault"] else "s")
            ax.plot(r["factor"], k, marker, color="g" if r["stable"] else "r", ms=8, mfc="none")
    ax.set_yticks(range(len(t["variants"])), list(t["variants"]))
    ax.set(xlabel="dt / acoustic limit 0.25 h / (c + U)", title="Taylor-Green 2D, Re = 100: stable (o), inaccurate "
           "(square), fault (x)")


def taylor_green_smoothing(table: dict, device: str, log=print, Re: float = 100.0, n_side: int = 50,
                           outputs: int = 20, ratios=(1.5, 1.75, 2.0, 2.25, 2.5, 3.0), variant: str = "shifting"):
    """``variant`` at each h / dx of ``ratios`` (the seed's error: the smoothing's O(h^2) against the
    quadrature's O(dx / h)): the largest amplitude and L2 errors of ``outputs`` frames to T, and the
    wall time over that of h = 2 dx in the same study."""
    for ratio in ratios:
        r = decay_run({"Re": Re, "n_side": n_side, "t_end": 1.0, "outputs": outputs, **VARIANTS[variant],
                       "h_over_dx": ratio}, device)
        table.setdefault("runs", {})[f"{ratio:g}"] = r
        log(f"h = {ratio:g} dx: " + (r["fault"] if "fault" in r else
                                    f"amplitude error {max_error(r['amplitude']):.4f}, L2 {max(r['l2_error']):.4f} "
                                    f"({r['wall_s']:.0f} s)"))


def max_error(amplitude) -> float:
    """The largest |amplitude / exact - 1| of a run."""
    return max(abs(a - 1) for a in amplitude)


def summary_taylor_green_smoothing(table: dict) -> list:
    p, runs = table["parameters"], table["runs"]
    base = runs.get("2", {}).get("wall_s")
    rows = []
    for ratio, r in runs.items():
        if "fault" in r:
            rows.append((f"Taylor-Green 2D, Re = {p['Re']:g}, {p['n_side']} across, {p['variant']}, h = {ratio} dx",
                         r["fault"], "none: the smoothing length's trade-off"))
            continue
        cost = f"; {r['wall_s'] / base:.2f}x the time of h = 2 dx" if base else ""
        rows.append((f"Taylor-Green 2D, Re = {p['Re']:g}, {p['n_side']} across, {p['variant']}, h = {ratio} dx: "
                     "largest amplitude error; L2 error to T", f"{100 * max_error(r['amplitude']):.1f}%; "
                     f"{100 * max(r['l2_error']):.1f}%{cost}", "1%; 3%"))
    return rows


def chart_taylor_green_smoothing(tables: list, axes):
    t = tables[-1]
    runs = {float(k): r for k, r in t["runs"].items() if "fault" not in r}
    ratios = sorted(runs)
    axes[0].plot(ratios, [100 * max_error(runs[h]["amplitude"]) for h in ratios], "o-", label="amplitude")
    axes[0].plot(ratios, [100 * max(runs[h]["l2_error"]) for h in ratios], "s-", label="L2")
    axes[0].axhline(1, color="C0", ls=":", label="1%")
    axes[0].axhline(3, color="C1", ls=":", label="3%")
    axes[0].set(xlabel="h / dx (support 2 h)", ylabel="largest error to T [%]",
                title=f"Taylor-Green 2D, Re = {t['parameters']['Re']:g}, {t['parameters']['n_side']} across")
    axes[1].plot([runs[h]["wall_s"] for h in ratios], [100 * max(runs[h]["l2_error"]) for h in ratios], "o-")
    for h in ratios:
        axes[1].annotate(f"{h:g}", (runs[h]["wall_s"], 100 * max(runs[h]["l2_error"])), fontsize=7)
    axes[1].set(xlabel=f"wall time to T [s] ({t['device_name']})", ylabel="largest L2 error [%]",
                title="accuracy against time, by h / dx")
    axes[0].legend(fontsize=7)


def taylor_green_re1000(table: dict, device: str, log=print, Re: float = 1000.0, n_side: int = 100, outputs: int = 10,
                        variant: str = "shifting, h = 3 dx", starts=(1, 2, 3), shear_seeds=(1e-4, 1e-3, 1e-2),
                        tolerance: float = 0.03):
    """``variant`` at Re = 1000, ``n_side`` across, to t = T, from each of the perturbed lattices
    ``starts`` (the displacements' seeds), with the amplitude of the box's shear modes; beside it
    the pseudo-spectral solution started from the vortex with shear modes of each amplitude in
    ``shear_seeds`` (analytic.taylor_green_seeded), and the largest of those seeds that keeps the
    vortex's amplitude within ``tolerance`` to T."""
    for start in starts:
        r = table.setdefault("runs", {})[str(start)] = decay_run(
            {"Re": Re, "n_side": n_side, "t_end": 1.0, "outputs": outputs, "seed": start, **VARIANTS[variant]}, device)
        log(f"{variant} at Re = {Re:g}, {n_side} across, start {start}: " + (
            r["fault"] if "fault" in r else f"amplitude {r['amplitude'][-1]:.4f} at T"))
    times = np.linspace(0.0, 1.0, outputs + 1)
    for seed in shear_seeds:
        table.setdefault("spectral", {})[f"{seed:g}"] = {k: v.tolist() for k, v in
                                                         taylor_green_seeded(Re, seed, times).items()}
    table["largest_seed"] = largest_seed(Re, tolerance)
    first = table["spectral"][f"{shear_seeds[0]:g}"]["shear"][-1]
    log(f"spectral: shear modes seeded at {shear_seeds[0]:g} grow to {first:.3g} at T; the vortex stays within "
        f"{tolerance:.0%} to T for seeds below {table['largest_seed']:.2g}")


def largest_seed(Re: float, tolerance: float, lo: float = 1e-5, hi: float = 1e-1, steps: int = 10) -> float:
    """The largest shear-mode seed (analytic.taylor_green_seeded) whose vortex amplitude is within
    ``tolerance`` of exact at T, by bisection in log(seed) (the amplitude falls monotonically with it)."""
    for _ in range(steps):
        mid = float(np.sqrt(lo * hi))
        if abs(taylor_green_seeded(Re, mid, [1.0])["amplitude"][-1] - 1) < tolerance:
            lo = mid
        else:
            hi = mid
    return lo


def summary_taylor_green_re1000(table: dict) -> list:
    p = table["parameters"]
    what = f"Taylor-Green 2D, Re = {p['Re']:g}, {p['n_side']} across, {p['variant']}"
    runs = {k: r for k, r in table["runs"].items() if "fault" not in r}
    faults = [f"start {k}: {r['fault']}" for k, r in table["runs"].items() if "fault" in r]
    rows = [(f"{what}: largest amplitude error to T, from the starts " + " / ".join(runs),
             " / ".join(f"{100 * max_error(r['amplitude']):.1f}%" for r in runs.values()) + "".join(
                 f"; {f}" for f in faults), "3%"),
            (f"{what}: amplitude of the box's shear modes / the vortex's at t/T = "
             f"{1 / p['outputs']:.2g}, from the same starts",
             " / ".join(f"{r['shear'][1]:.2g}" for r in runs.values()),
             f"below {table['largest_seed']:.1g} at the start (the spectral solution's bound for 3% at T)")]
    seed = f"{p['shear_seeds'][0]:g}"
    growth = table["spectral"][seed]["shear"][-1] / p["shear_seeds"][0]
    rows.append((f"Taylor-Green 2D, Re = {p['Re']:g}, pseudo-spectral 64^2: growth of the shear modes to T, relative "
                 "to the vortex", f"{growth:.0f}x", "none: the vortex lattice is unstable"))
    return rows


def chart_taylor_green_re1000(tables: list, axes):
    t = tables[-1]
    for (start, r), marker in zip(t["runs"].items(), "os^v"):
        if "fault" in r:
            continue
        label = f"warpsph {t['parameters']['variant']}, start {start}"
        axes[0].plot(r["time"], r["amplitude"], marker + "-", ms=3, label=label)
        axes[1].semilogy(r["time"][1:], r["shear"][1:], marker + "-", ms=3, label=label)
    for seed, s in t["spectral"].items():
        axes[0].plot(s["time"], s["amplitude"], "--", label=f"spectral, shear seeded at {seed}")
        axes[1].semilogy(s["time"], s["shear"], "--", label=f"spectral, shear seeded at {seed}")
    axes[0].axhspan(0.97, 1.03, color="0.85", label="3% band")
    axes[0].set(xlabel="t / T", ylabel="mode amplitude / exact",
                title=f"Taylor-Green 2D, Re = {t['parameters']['Re']:g}, {t['parameters']['n_side']} across")
    axes[1].set(xlabel="t / T", ylabel="shear modes / vortex amplitude", title="the box's shear modes")
    for ax in axes:
        ax.legend(fontsize=7)


register("taylor-green-re1000", taylor_green_re1000, chart_taylor_green_re1000, 2, summary_taylor_green_re1000)
register("taylor-green-2d", taylor_green_2d, chart_taylor_green_2d, 4, summary_taylor_green_2d)
register("taylor-green-stability", taylor_green_stability, chart_taylor_green_stability, 1,
         summary_taylor_green_stability)
register("taylor-green-smoothing", taylor_green_smoothing, chart_taylor_green_smoothing, 2,
         summary_taylor_green_smoothing)


# the 512^3 spectral DNS of the High-Order CFD Workshop (case C3.5, Brachet et al. 1983's flow): the
# peak of the dissipation rate -dE/dt [V0^3 / L] and its time [L / V0], near these values (the
# workshop's file spectral_Re1600_512.gdiag, which holds the whole curve, is not in this repository)
REFERENCE_PEAK_3D = (0.0127, 9.0)


def taylor_green_3d(table: dict, device: str, log=print, Re: float = 1600.0, resolutions: tuple | None = None,
                    t_end: float = 12.0,
                    outputs: int = 48, variant: str = "shifting", h_over_dx: float = 2.0):
    """The 3D vortex at Re = 1600 to t_end L / V0 at each resolution (particles along the box side
    2 pi L): E(t), -dE/dt and its peak against the spectral DNS's. ``variant`` at ``h_over_dx``
    (support 4 dx: 270 neighbours, where the 2D setting's 4.5 dx would take 380). ``resolutions``
    default to 24 and 32 on a CPU, 64 and 128 on a GPU (256^3 takes about 16,000 steps: under
    ``--work DIR`` a call stopped by its time limit leaves a checkpoint that the next continues)."""
    for n in resolutions or ((64, 128) if device.startswith("cuda") else (24, 32)):
        r = table.setdefault("runs", {})[str(n)] = decay_run(
            {"dim": 3, "Re": Re, "n_side": n, "t_end": t_end, "outputs": outputs, **VARIANTS[variant],
             "h_over_dx": h_over_dx}, device, log)
        if "fault" in r:
            log(f"{n}^3: {r['fault']}")
            continue
        k = int(np.argmax(r["dissipation"]))
        r["peak"] = [r["dissipation"][k], r["dissipation_time"][k]]
        log(f"{n}^3: peak -dE/dt {r['peak'][0]:.5f} at t = {r['peak'][1]:.2f} ({r['steps']} steps, "
            f"{1e3 * r['step_s']:.1f} ms per step of {n ** 3} particles)")


def summary_taylor_green_3d(table: dict) -> list:
    rate, time = REFERENCE_PEAK_3D
    rows = []
    for n, r in table["runs"].items():
        what = f"Taylor-Green 3D, Re = {table['parameters']['Re']:g}, {n}^3: peak -dE/dt; its time"
        if "peak" not in r:
            rows.append((what, r.get("fault", "did not reach the peak"), f"within 10% of {rate:g}; of {time:g}"))
            continue
        speed = f"; {1e3 * r['step_s']:.1f} ms per step of {int(n) ** 3} particles" if "step_s" in r else ""
        rows.append((what, f"{r['peak'][0]:.4f} ({100 * (r['peak'][0] / rate - 1):+.0f}%); {r['peak'][1]:.2f} "
                     f"({100 * (r['peak'][1] / time - 1):+.0f}%){speed}",
                     f"within 10% of {rate:g}; of {time:g} (256^3)"))
    peaks = [(int(n), r["peak"]) for n, r in table["runs"].items() if "peak" in r]
    if len(peaks) > 1:
        errors = [(n, abs(p[0] / rate - 1), abs(p[1] / time - 1)) for n, p in sorted(peaks)]
        falls = all(b[1] < a[1] and b[2] < a[2] for a, b in zip(errors, errors[1:]))
        rows.append(("Taylor-Green 3D: error of the peak rate; of its time, against resolution",
                     ", ".join(f"{n}^3: {100 * e:.0f}%; {100 * t:.0f}%" for n, e, t in errors)
                     + (" (falls)" if falls else " (does not fall)"), "falls with resolution"))
    return rows


def chart_taylor_green_3d(tables: list, axes):
    (ax,) = axes
    for t in tables:
        for n, r in t["runs"].items():
            if "dissipation" in r:
                ax.plot(r["dissipation_time"], r["dissipation"], "-", label=f"{n}^3 ({t['device']})")
    ax.plot(*REFERENCE_PEAK_3D[::-1], "k*", ms=12, label="spectral DNS peak")
    ax.set(xlabel="t V0 / L", ylabel="-dE/dt [V0^3 / L]", title="Taylor-Green 3D, Re = 1600")
    ax.legend(fontsize=7)


register("taylor-green-3d", taylor_green_3d, chart_taylor_green_3d, 1, summary_taylor_green_3d)


# PySPH's cases: label -> (scheme, extra arguments of its example); its kernel is the quintic spline
PYSPH_CASES = {"wcsph": ("wcsph", ()), "tvf": ("tvf", ()),
               "tvf, h = 1.33 dx, perturbed by 0.05 dx": ("tvf", ("--hdx", "1.3333", "--perturb", "0.05"))}


def pysph_taylor_green(table: dict, device: str, log=print, Re: float = 100.0, nx: int = 50, t_end: float = 1.0,
                       cases=tuple(PYSPH_CASES)):
    """PySPH's own taylor_green example (PYSPH_CASES: its wcsph and tvf schemes at its defaults,
    quintic spline, h = dx, c = 10 U, and tvf with the support of 4 dx and a perturbed start) at
    the same Re and resolution, measured as taylor_green is (bench/pysph_decay.py), beside
    warpsph's runs in the same process. PySPH runs in the Python of $PYSPH_PYTHON (an environment
    with PySPH 1.0b2: pip install pysph)."""
    python = os.environ.get("PYSPH_PYTHON", sys.executable)
    if subprocess.run([python, "-c", "import pysph"], capture_output=True).returncode != 0:
        raise RuntimeError(f"PySPH does not import in {python}: install it (pip install pysph) and set PYSPH_PYTHON "
                           "to that environment's python")
    script = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "pysph_decay.py")
    if not os.path.exists(script):
        raise FileNotFoundError(f"{script}: run from a source checkout (bench/ is not installed)")
    for case in cases:
        scheme, extra = PYSPH_CASES[case]
        with tempfile.TemporaryDirectory() as tmp:
            out = subprocess.run([python, script, scheme, str(nx), str(Re), str(t_end), tmp, *extra], check=True,
                                 capture_output=True, text=True).stdout.strip().splitlines()[-1]
        r = table.setdefault("pysph", {})[case] = json.loads(out)
        log(f"PySPH {r['pysph']} {case}: amplitude {r['amplitude'][-1]:.4f}, L2 {r['l2_error'][-1]:.4f} at "
            f"t/T = {r['time'][-1]:.2f} ({r['wall_s']:.0f} s)")
    for name in ("plain, quintic h = dx", "shifting", "transport"):
        r = table.setdefault("this", {})[name] = decay_run(
            {"Re": Re, "n_side": nx, "t_end": t_end, "outputs": 10, **VARIANTS[name]}, device)
        log(f"warpsph {name}: amplitude {r['amplitude'][-1]:.4f}, L2 {r['l2_error'][-1]:.4f} ({r['wall_s']:.0f} s)")


def summary_pysph_taylor_green(table: dict) -> list:
    p = table["parameters"]
    rows = []
    for code, runs in (("PySPH", table.get("pysph", {})), ("warpsph", table.get("this", {}))):
        for name, r in runs.items():
            if "fault" in r:
                continue
            rows.append((f"Taylor-Green 2D, Re = {p['Re']:g}, {p['nx']} across, {code} {name}: amplitude; L2 error at "
                         f"t/T = {r['time'][-1]:.2f}", f"{r['amplitude'][-1]:.3f}; {100 * r['l2_error'][-1]:.1f}%",
                         "side by side, same machine"))
    return rows


def chart_pysph_taylor_green(tables: list, axes):
    t = tables[-1]
    for code, key, style in (("PySPH", "pysph", "--"), ("warpsph", "this", "-")):
        for name, r in t.get(key, {}).items():
            if "fault" in r:
                continue
            axes[0].plot(r["time"], r["amplitude"], style, label=f"{code} {name}")
            axes[1].semilogy(r["time"][1:], r["l2_error"][1:], style, label=f"{code} {name}")
    axes[0].set(xlabel="t / T", ylabel="mode amplitude / exact", title="Taylor-Green 2D, Re = 100: PySPH and warpsph")
    axes[1].set(xlabel="t / T", ylabel="L2 velocity error")
    for ax in axes:
        ax.legend(fontsize=7)


register("pysph-taylor-green", pysph_taylor_green, chart_pysph_taylor_green, 2, summary_pysph_taylor_green)
