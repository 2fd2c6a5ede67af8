"""Validation study of nonlocal diffusion: the seed's error decomposition (integral, quadrature,
anisotropy) and the accuracy against wall-clock time."""

import numpy as np

from warpsph.measure import convergence_order
from warpsph.params import resolve
from warpsph.studies.registry import register

CASES = (("dirichlet", "square", "o-"), ("dirichlet", "strip", "s-"), ("neumann", "strip", "^-"),
         ("neumann", "square", "^--"), ("mixed", "strip", "v-"))
KERNELS = (("quintic", "o-"), ("wendland_c2", "s--"))


def nonlocal_errors(table: dict, device: str, log=print, sizes=(10, 20, 40, 80), h=0.075,
                    h_over_dx=(3.0, 2.25, 1.5, 1.2, 1.0, 0.8), chis=(0.0, 0.05, 0.1, 0.2, 0.3),
                    speed_sizes=(10, 20, 40, 60)):
    """The seed's error decomposition for nonlocal diffusion: error against h at fixed Delta/h
    (h/dx = 1.5; squares up to 40 across), against Delta/h at fixed ``h``, against the disorder chi
    (square 20 across, mean of 3 seeds; two kernels), and against wall-clock time."""
    from warpsph.scenarios.nonlocal_diffusion import PARAMS, error

    def err(**kw):
        r = error(resolve(PARAMS, kw), device)
        return r["l2_error"], r["wall_time"]

    for case, geometry, _ in CASES:
        ns = list(sizes[:3] if geometry == "square" else sizes)
        e = [err(case=case, geometry=geometry, n_across=n)[0] for n in ns]
        order = convergence_order(ns, e)
        table[f"{case}_{geometry}_h"] = {"n": ns, "error": e, "order": order}
        log(f"{case} on the {geometry}, h/dx = 1.5: errors {np.array2string(np.array(e), precision=3)}, order {order:.2f}")
    ratios = np.array(h_over_dx)
    for kernel, _ in KERNELS:
        e = np.array([err(case="dirichlet", geometry="strip", n_across=round(r / h), h_over_dx=r, kernel=kernel)[0]
                      for r in ratios])
        # the integral error C1 h^2 is the same at every Delta/h: the quadrature part is what the
        # error adds over its value at the finest Delta/h
        extra = np.abs(e[1:] - e[0])
        keep = extra > 1e-3 * e[0]
        slope = np.polyfit(np.log(1 / ratios[1:][keep]), np.log(extra[keep]), 1)[0] if keep.sum() > 1 else np.nan
        table[f"quadrature_{kernel}"] = {"h": h, "delta_over_h": (1 / ratios).tolist(), "error": e.tolist(),
                                         "slope": slope}
        log(f"quadrature, {kernel}: h = {h}, Delta/h = {np.round(1 / ratios, 3)}: errors {np.array2string(e, precision=3)}; "
            f"slope of the excess over Delta/h = 1/3: {slope:.2f}")
    for kernel, _ in KERNELS:
        e = [float(np.mean([err(case="dirichlet", geometry="square", n_across=20, kernel=kernel, chi=c, seed=s)[0]
                            for s in (1, 2, 3)])) for c in chis]
        table[f"anisotropy_{kernel}"] = {"chi": list(chis), "error": e}
        log(f"anisotropy, {kernel}, square 20 across, h/dx = 1.5: chi {list(chis)}: errors "
            f"{np.array2string(np.array(e), precision=3)}")
    for kernel, _ in KERNELS:
        pts = [err(case="dirichlet", geometry="square", n_across=n, kernel=kernel) for n in speed_sizes]
        table[f"speed_{kernel}"] = {"n": list(speed_sizes), "error": [p[0] for p in pts], "wall_s": [p[1] for p in pts]}
        log(f"accuracy/time, {kernel}: " + ", ".join(f"{n}: {p[0]:.2e} in {p[1]:.2f} s" for n, p in zip(speed_sizes, pts)))


def chart_nonlocal_errors(tables: list, ax):
    table = tables[-1]
    for case, geometry, marker in CASES:
        r = table[f"{case}_{geometry}_h"]
        ax[0].loglog(1.5 / np.array(r["n"]), r["error"], marker, label=f"{case}, {geometry}: order {r['order']:.2f}")
    ax[0].set(xlabel="h", ylabel="relative L2 error", title="integral error: h at fixed Delta/h = 2/3")
    ax[0].legend(fontsize=8)
    for kernel, marker in KERNELS:
        r = table[f"quadrature_{kernel}"]
        ax[1].loglog(r["delta_over_h"], r["error"], marker, label=f"{kernel}: excess slope {r['slope']:.2f}")
        ax[1].set(xlabel="Delta / h", ylabel="relative L2 error", title=f"quadrature error: Delta/h at fixed h = {r['h']}")
    ax[1].legend(fontsize=8)
    for kernel, marker in KERNELS:
        r = table[f"anisotropy_{kernel}"]
        ax[2].plot(r["chi"], r["error"], marker, label=kernel)
    ax[2].set(xlabel="chi (displacement / Delta)", ylabel="relative L2 error (mean of 3 seeds)", yscale="log",
              title="anisotropy error: particle disorder")
    ax[2].legend()
    for kernel, marker in KERNELS:
        r = table[f"speed_{kernel}"]
        ax[3].loglog(r["wall_s"], r["error"], marker, label=f"{kernel} ({', '.join(map(str, r['n']))} across)")
    ax[3].set(xlabel=f"wall-clock time on {table['device_name']} [s]", ylabel="relative L2 error",
              title="2D Dirichlet: accuracy against time")
    ax[3].legend(fontsize=8)


def summary_nonlocal_errors(table: dict) -> list:
    rows = [(f"nonlocal diffusion, h at fixed Delta/h = 2/3: order of the relative L2 error, " + ", ".join(
        f"{case} {geometry}" for case, geometry, _ in CASES), ", ".join(
        f"{table[f'{case}_{geometry}_h']['order']:.2f}" for case, geometry, _ in CASES), "order 1.8 to 2.2 (squares)")]
    rows.append(("quadrature error: slope of the excess error against Delta/h at fixed h (quintic, Wendland C2)",
                 ", ".join(f"{table[f'quadrature_{k}']['slope']:.2f}" for k, _ in KERNELS), "study"))
    rows.append(("anisotropy: error at chi = 0 / 0.3 (quintic; Wendland C2)", "; ".join(
        f"{table[f'anisotropy_{k}']['error'][0]:.2g} / {table[f'anisotropy_{k}']['error'][-1]:.2g}" for k, _ in KERNELS),
        "study"))
    return rows


register("nonlocal-errors", nonlocal_errors, chart_nonlocal_errors, 4, summary_nonlocal_errors)
