"""Validation studies of walls that move: the lid-driven cavity (its lid's surface sliding along
itself) against Ghia, Ghia and Shin (1982) at two resolutions."""


from warpsph.scenarios.cavity import GHIA_U, GHIA_V, GHIA_X, GHIA_Y, rms_bound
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
