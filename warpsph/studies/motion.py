"""Validation studies of walls that move: the lid-driven cavity (its lid's surface sliding along
itself) against Ghia, Ghia and Shin (1982) at two resolutions; circular Couette flow between
cylinders whose surfaces turn along themselves, against its exact profile and torque."""

import numpy as np

from warpsph.scenarios.cavity import GHIA_U, GHIA_V, GHIA_X, GHIA_Y, rms_bound
from warpsph.scenarios.taylor_couette import bounds
from warpsph.studies.registry import register, run_case


def cavity(table: dict, device: str, log=print, resolutions=(20, 50)):
    """The cavity's default run (Re = 100, 20 L / U) at each of ``resolutions`` particles across:
    u along x = L / 2 and v along y = L / 2 at Ghia's points, averaged over the last 5 L / U, and
    their rms deviations from Ghia's table / U."""
    for n in resolutions:
        r = table.setdefault("runs", {})[str(n)] = run_case("cavity", {"n_across": n}, device, log)
        log(f"cavity, {n} across: rms deviation u {r['u_rms_over_U']:.4f} U, v {r['v_rms_over_U']:.4f} U; "
            f"{r['wall_s']:.0f} s")


def chart_cavity(tables: list, axes):
    up, across = axes
    up.plot(GHIA_U, GHIA_Y, "ko", label="Ghia et al. (1982)")
    across.plot(GHIA_X, GHIA_V, "ko", label="Ghia et al. (1982)")
    for table in tables:
        for n, r in table["runs"].items():
            label = f"{table['device']}, {n} across"
            up.plot(r["u_centreline_over_U"], GHIA_Y[1:-1], "-", label=label)
            across.plot(GHIA_X[1:-1], r["v_centreline_over_U"], "-", label=label)
    up.set(xlabel="u / U at x = L / 2", ylabel="y / L", title="lid-driven cavity, Re = 100")
    across.set(xlabel="x / L", ylabel="v / U at y = L / 2")
    for a in (up, across):
        a.legend(fontsize=7)


def summary_cavity(table: dict) -> list:
    rows = []
    for n, r in table["runs"].items():
        bound = rms_bound(int(n))
        rows.append((f"lid-driven cavity, Re = 100, {n} across: rms deviation of u and v along the centrelines from "
                     "Ghia et al. (1982), the mean over the last 5 L / U",
                     f"{r['u_rms_over_U']:.4f} U / {r['v_rms_over_U']:.4f} U", f"{bound:g} U" if bound else "none"))
    return rows


register("cavity", cavity, chart_cavity, 2, summary_cavity)


def taylor_couette(table: dict, device: str, log=print, resolutions=(10, 20, 40), forms=("central", "morris")):
    """The taylor_couette scenario at each of ``resolutions`` rings across the gap, the inner and
    then the outer cylinder turning, in each viscous form of ``forms`` (Morris's at the coarsest
    resolution only: its torque's error is that of its traction, not of the resolution)."""
    for form in forms:
        for n in resolutions if form == "central" else resolutions[:1]:
            for turning in ("inner", "outer"):
                key = f"{form}-{turning}-{n}"
                r = table.setdefault("runs", {})[key] = run_case(
                    "taylor_couette", {"n_gap": n, "turning": turning, "viscous_form": form}, device, log)
                log(f"taylor-couette, {form}, {turning} turning, {n} across: profile {r['mean_profile_error']:.4f} "
                    f"(particles {r['mean_particle_error']:.4f}), torque / exact {r['mean_torque_over_exact']:.4f}; "
                    f"{r['wall_s']:.0f} s")


def chart_taylor_couette(tables: list, axes):
    profile, convergence = axes
    for table in tables:
        runs = table["runs"]
        finest = max(int(k.split("-")[-1]) for k in runs)
        for turning, style in (("inner", "-"), ("outer", "--")):
            r = runs.get(f"central-{turning}-{finest}")
            if r is not None:
                x = np.asarray(r["ring_position"])
                profile.plot(x, r["ring_speed"], "o", ms=3, label=f"{table['device']}, {turning} turning, {finest} across")
            for form, marker in (("central", "o"), ("morris", "s")):
                ns = sorted(int(k.split("-")[-1]) for k in runs if k.startswith(f"{form}-{turning}-"))
                if ns:
                    convergence.loglog(ns, [runs[f"{form}-{turning}-{n}"]["mean_profile_error"] for n in ns], marker + style,
                                       label=f"profile, {form}, {turning}")
                    convergence.loglog(ns, [abs(runs[f"{form}-{turning}-{n}"]["mean_torque_over_exact"] - 1) for n in ns],
                                       marker + style, mfc="none", label=f"torque, {form}, {turning}")
    a_over_r = 0.5
    s = np.linspace(0.0, 1.0, 200)
    r = a_over_r + (1 - a_over_r) * s  # r / R
    span = 1 - a_over_r ** 2
    inner = (-a_over_r ** 2 / span * r + a_over_r ** 2 / span / r) / a_over_r  # u / (Omega a)
    outer = r / span - a_over_r ** 2 / span / r  # u / (Omega R)
    profile.plot(s, inner, "k-", lw=1, label="A r + B / r")
    profile.plot(s, outer, "k--", lw=1)
    profile.set(xlabel="(r - a) / (R - a)", ylabel="u_theta / (Omega r_turning)", title="circular Couette flow, a / R = 1/2")
    ns = np.array([10, 40])
    convergence.loglog(ns, bounds(10)[0] * 10 / ns, "k:", lw=1, label="profile bound")
    convergence.loglog(ns, bounds(10)[1] * 10 / ns, "k-.", lw=1, label="torque bound")
    convergence.set(xlabel="rings across the gap", ylabel="relative error")
    for a in (profile, convergence):
        a.legend(fontsize=6)


def summary_taylor_couette(table: dict) -> list:
    rows = []
    for key, r in table["runs"].items():
        form, turning, n = key.split("-")
        profile, torque = bounds(int(n))
        rows.append((f"circular Couette flow, a / R = 1/2, {turning} cylinder turning, {n} rings across, {form} viscous "
                     "form: relative L2 error of the profile u_theta(r) (of the particles' own u_theta) / torque on the "
                     "inner cylinder over 4 pi mu Omega a^2 R^2 / (R^2 - a^2), means over the last quarter",
                     f"{r['mean_profile_error']:.4f} ({r['mean_particle_error']:.4f}) / {r['mean_torque_over_exact']:.4f}",
                     f"{profile:.3g} / 1 +- {torque:.3g}" if form == "central" else "none (the traction mu (n . grad) v)"))
    return rows


register("taylor-couette", taylor_couette, chart_taylor_couette, 2, summary_taylor_couette)
