"""The static contact angle on a curved solid: a 2D drop on a disc (the scene ``grain_drop``)
against Young's law, from a start on each side of theta0."""

import numpy as np

from warpsph.grain_angle import grain_contact_angle
from warpsph.scenarios.grain_drop import grain
from warpsph.scenarios.multiphase import CONTACT_ANGLE_BOUND, FLUID_A, FLUID_B
from warpsph.studies.multiphase import SETTLED
from warpsph.studies.registry import register
from warpsph.studies.relax import relax

START_OFFSET = 15.0  # degrees: the starting discs meet the grain at theta0 -+ this


def grain_angle(solver, p: dict) -> float:
    """Contact angle [degrees] inside fluid a of the drop on the grain now (the layer h_int round the
    grain left out); NaN while the cap lies within that layer (a low start, before it recedes)."""
    x = solver.state.x.numpy()[:, :p["dim"]]
    ball = grain(p)
    try:
        return grain_contact_angle(x, solver.state.phase.numpy(), FLUID_A, FLUID_B, p["dx"], ball.centre, ball.radius,
                                   p["h_int_over_dx"] * p["dx"])
    except ValueError:
        return float("nan")


def grain_angles(table: dict, device: str, log=print, angles=(60, 90, 120), radius_dx: int = 12,
                 grain_ratio: float = 3.0, steps: int = 8000, samples: int = 50):
    """The settled angle of a drop of R_d = radius_dx spacings on a disc of R_c = grain_ratio R_d for
    each theta0 of ``angles``, started at theta0 - START_OFFSET and theta0 + START_OFFSET (the
    scene's kB T frees the line); the angle is the mean of the two starts' (each the mean of the
    last fifth of ``samples`` over ``steps`` steps), half their difference its hysteresis; each start
    must settle within the bound, so a line pinned on its way fails."""
    side = int(np.ceil(2 * (1 + grain_ratio) * radius_dx + 9)) + 3
    for theta in angles:
        sides = []
        for start in (theta - START_OFFSET, theta + START_OFFSET):
            over = {"theta0": theta, "start_angle": start, "n_x": side, "drop_radius": radius_dx * 1e-5,
                    "grain_ratio": grain_ratio}
            run = relax("grain_drop", over, device, steps, samples, grain_angle)
            v = np.asarray(run["values"])
            fifth = max(len(v) // 5, 1)
            last, before = float(np.nanmean(v[-fifth:])), float(np.nanmean(v[-2 * fifth:-fifth]))
            sides.append({"start": start, "theta": last, "drift": last - before, "settled": abs(last - before) < SETTLED,
                          "series": run["values"], "steps": run["steps"], "wall_s": run["wall_s"],
                          "failure": run["failure"]})
            log(f"grain R_c = {grain_ratio:g} R_d, R_d = {radius_dx} dx, theta0 = {theta}, from {start:g}: theta = "
                f"{last:.1f} ({last - before:+.2f} over the fifth before) {run['failure']}")
        measured = [s["theta"] for s in sides]
        table.setdefault("angles", []).append({"theta0": theta, "theta": float(np.mean(measured)),
                                               "hysteresis": 0.5 * abs(measured[1] - measured[0]), "sides": sides})
        log(f"grain, theta0 = {theta}: theta = {np.mean(measured):.1f} +- {0.5 * abs(measured[1] - measured[0]):.1f}")
    table.update(radius_dx=radius_dx, grain_ratio=grain_ratio)


def chart_grain_angles(tables: list, axes):
    series, angles = axes
    for table in tables:
        for row, colour in zip(table["angles"], ("C0", "C1", "C2", "C3", "C4")):
            for s, style in zip(row["sides"], ("-", "--")):
                series.plot(s["steps"], s["series"], style, color=colour,
                            label=f"theta0 = {row['theta0']}, from {s['start']:g}")
            series.axhline(row["theta0"], color=colour, lw=0.6)
        t0 = [r["theta0"] for r in table["angles"]]
        angles.errorbar(t0, [r["theta"] for r in table["angles"]], yerr=[r["hysteresis"] for r in table["angles"]],
                        fmt="o", label=f"{table['device']}, R_d = {table['radius_dx']} dx, R_c = {table['grain_ratio']:g} R_d")
    series.set(xlabel="step", ylabel="theta [degrees]", title="contact angle on a disc against time")
    series.legend(fontsize=6)
    angles.plot([30, 150], [30, 150], "k-", lw=0.8)
    angles.set(xlabel="theta0 [degrees]", ylabel="theta [degrees]",
               title="settled angle (mean of the two starts; bars: half their difference)")
    angles.legend(fontsize=7)


def summary_grain_angles(table: dict) -> list:
    rows = []
    for row in table["angles"]:
        starts = ", ".join(f"from {s['start']:g}: {s['theta']:.1f}" for s in row["sides"])
        worst = max(abs(s["theta"] - row["theta0"]) for s in row["sides"])
        rows.append((f"2D drop on a disc, R_d = {table['radius_dx']} dx, R_c = {table['grain_ratio']:g} R_d, theta0 = "
                     f"{row['theta0']}: largest |theta - theta0| [degrees] of the two starts ({starts}; mean "
                     f"{row['theta']:.1f})", f"{worst:.2f}", f"{CONTACT_ANGLE_BOUND:g}"))
    return rows


register("grain-angles", grain_angles, chart_grain_angles, 2, summary_grain_angles)
