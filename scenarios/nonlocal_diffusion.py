"""Nonlocal diffusion with volume constraints on a unit strip, square or cube (seed, slides 9-11).

Cases, each with its analytic solution (k the diffusion coefficient, lambda the decay rate):
  dirichlet   c = exp(-lambda t) prod_a sin(pi x_a), c = g on Gamma_d (all faces)
  neumann     c = exp(-lambda t) prod_a cos(pi x_a), dc/dn = 0 on Gamma_n (all faces)
  mixed       c = exp(-pi^2 k t / 4) sin(pi x / 2): Dirichlet at x = 0, Neumann at x = 1 (strip)
  variable_k  steady, k = 1 + x, c(0) = 0, c(1) = 1: c = ln(1 + x) / ln 2 (strip)
  flux        steady, c(0) = 0, imposed dc/dn = q at x = 1: c = q x (strip)
The strip is periodic along y (1D-like). Interior particles can be displaced by up to chi Delta
(uniform in each axis) to measure the anisotropy error. The check bounds the relative L2 error by
1.5 x the stored error of the case on the lattice (quintic, h = 1.5 dx) at the finest stored
resolution at or below n_across (STORED_ERRORS); the default takes 2 s on one CPU core.
"""

import json
import math
import os

import h5py
import numpy as np

from warpsph.analytic import relative_l2
from warpsph.kernels.nonlocal_diffusion import DIRICHLET, INTERIOR, NEUMANN
from warpsph.kernels.smoothing import get_kernel
from warpsph.nonlocal_diffusion import DiffusionProblem, solve
from warpsph.params import Param, ParameterError
from warpsph.scenario import Check, Scenario

CASES = ("dirichlet", "neumann", "mixed", "variable_k", "flux")
STRIP_ONLY = ("mixed", "variable_k", "flux")

# relative L2 error of each case on the lattice, quintic h = 1.5 dx, by particles across: the
# nonlocal-errors study (docs/figures/nonlocal-errors.cpu.json) and tests/test_nonlocal_diffusion.py
STORED_ERRORS = {("dirichlet", "strip"): {10: 1.76e-2, 20: 4.03e-3, 40: 8.53e-4, 80: 9.43e-5},
                 ("neumann", "strip"): {10: 1.59e-2, 20: 3.79e-3, 40: 8.25e-4, 80: 9.28e-5},
                 ("mixed", "strip"): {10: 4.03e-3, 20: 8.53e-4, 40: 9.41e-5, 80: 5.54e-7},
                 ("variable_k", "strip"): {20: 9.6e-5}, ("flux", "strip"): {20: 2.4e-5},
                 ("dirichlet", "square"): {10: 3.53e-2, 20: 8.25e-3, 40: 1.87e-3},
                 ("neumann", "square"): {10: 3.21e-2, 20: 7.78e-3, 40: 1.81e-3},
                 ("dirichlet", "cube"): {10: 5.1e-2}}
MARGIN = 1.5  # bound / stored error: a wrong boundary treatment (6.5e-2 on the square) fails

PARAMS = {
    "case": Param("dirichlet", "", "boundary-value problem", choices=CASES),
    "geometry": Param("strip", "", "unit strip (periodic in y), square or cube", choices=("strip", "square", "cube")),
    "n_across": Param(20, "", "particles across the unit length", low=4, high=2048),
    "kernel": Param("quintic", "", "smoothing kernel", choices=("quintic", "wendland_c2")),
    "h_over_dx": Param(1.5, "", "smoothing length / particle spacing", low=0.8, high=4.0),
    "k": Param(1.0, "m^2/s", "diffusion coefficient (variable_k: k = k (1 + x))", low=0.0, low_open=True),
    "flux": Param(1.0, "1/m", "imposed dc/dn at x = 1 (flux case)"),
    "chi": Param(0.0, "", "particle disorder: displacement up to chi Delta", low=0.0, high=0.45),
    "seed": Param(1, "", "seed of the disorder", low=0),
    "layer_factor": Param(1.0, "", "boundary layer thickness / kernel support", low=0.0, low_open=True, high=3.0),
    "renormalise": Param(False, "", "make the operator's second moment exact on the particles"),
    "dt": Param(0.0, "s", "fixed time step; 0 takes the diffusive limit 0.1 h^2 / k_max", low=0.0),
}


def build(p: dict):
    """(DiffusionProblem, exact(x, t), t_end or None for steady)."""
    case, geometry = p["case"], p["geometry"]
    if case in STRIP_ONLY and geometry != "strip":
        raise ParameterError(f"parameter 'case' = {case!r} is set on the strip only; allowed geometry: strip")
    kern = get_kernel(p["kernel"])
    n = p["n_across"]
    dx = 1.0 / n
    h = p["h_over_dx"] * dx
    support = kern.support(h)
    layers = math.ceil(p["layer_factor"] * support / dx * (1 - 1e-9))
    dim = 3 if geometry == "cube" else 2
    bounded = [True, geometry != "strip", geometry == "cube"][:dim]
    n_y = 2 * math.ceil(support * (1 + 1e-6) / dx) + 1  # periodic width of the strip: two search radii
    axes = []
    for a in range(dim):
        if bounded[a]:
            axes.append((np.arange(-layers, n + layers) + 0.5) * dx)
        else:
            axes.append((np.arange(n_y) + 0.5) * dx)
    grids = np.meshgrid(*axes, indexing="ij")
    x = np.zeros((grids[0].size, 3))
    for a in range(dim):
        x[:, a] = grids[a].ravel()
    inside = np.all([(x[:, a] > 0) & (x[:, a] < 1) for a in range(dim) if bounded[a]], axis=0)
    # mirror image of every particle across the faces it lies beyond (lattice sites, before disorder)
    site = np.rint(x[:, :dim] / dx - 0.5).astype(int)
    mirrored = site.copy()
    for a in range(dim):
        if bounded[a]:
            mirrored[:, a] = np.where(site[:, a] < 0, -1 - site[:, a], np.where(site[:, a] >= n, 2 * n - 1 - site[:, a],
                                                                               site[:, a]))
    index = {tuple(s): i for i, s in enumerate(site)}
    mirror = np.array([index[tuple(m)] for m in mirrored], dtype=np.int32)
    gap = (site - mirrored) * dx  # x_j - x_mirror on the lattice
    rng = np.random.default_rng(p["seed"])
    x[inside, :dim] += rng.uniform(-p["chi"] * dx, p["chi"] * dx, (inside.sum(), dim))
    k0 = p["k"]
    kind = np.where(inside, INTERIOR, DIRICHLET)
    offset = np.zeros(len(x))
    k = np.full(len(x), k0)
    xb = [x[:, a] for a in range(dim)]
    nb = sum(bounded)
    decay_rate, t_end = 0.0, None
    g_steady = np.zeros(len(x))
    g_decay = np.zeros(len(x))
    c0 = np.zeros(len(x))
    if case == "dirichlet":
        decay_rate = nb * math.pi**2 * k0
        shape = np.prod([np.sin(math.pi * xb[a]) for a in range(dim) if bounded[a]], axis=0)
        g_decay, c0, t_end = shape, shape, 1.0 / decay_rate
        exact = lambda y, t: np.exp(-decay_rate * t) * np.prod([np.sin(math.pi * y[:, a]) for a in range(dim) if bounded[a]], axis=0)  # noqa: E731
    elif case == "neumann":
        decay_rate = nb * math.pi**2 * k0
        kind = np.where(inside, INTERIOR, NEUMANN)
        c0, t_end = np.prod([np.cos(math.pi * xb[a]) for a in range(dim) if bounded[a]], axis=0), 1.0 / decay_rate
        exact = lambda y, t: np.exp(-decay_rate * t) * np.prod([np.cos(math.pi * y[:, a]) for a in range(dim) if bounded[a]], axis=0)  # noqa: E731
    elif case == "mixed":
        decay_rate = math.pi**2 * k0 / 4
        kind = np.where(inside, INTERIOR, np.where(x[:, 0] < 0, DIRICHLET, NEUMANN))
        g_decay = np.sin(math.pi * x[:, 0] / 2)
        c0, t_end = g_decay, 1.0 / decay_rate
        exact = lambda y, t: np.exp(-decay_rate * t) * np.sin(math.pi * y[:, 0] / 2)  # noqa: E731
    elif case == "variable_k":
        k = k0 * (1.0 + x[:, 0])
        g_steady = np.log1p(x[:, 0]) / math.log(2.0)
        exact = lambda y, t: np.log1p(y[:, 0]) / math.log(2.0)  # noqa: E731
    else:  # flux
        q = p["flux"]
        kind = np.where(inside, INTERIOR, np.where(x[:, 0] < 0, DIRICHLET, NEUMANN))
        offset = q * gap[:, 0]  # dc/dn = q on the face x = 1, outward normal +x
        g_steady = q * x[:, 0]
        exact = lambda y, t: q * y[:, 0]  # noqa: E731
    lo = tuple([-layers * dx if bounded[a] else 0.0 for a in range(dim)] + [0.0] * (3 - dim))
    hi = tuple([1 + layers * dx if bounded[a] else n_y * dx for a in range(dim)] + [0.0] * (3 - dim))
    periodic = tuple([not bounded[a] for a in range(dim)] + [False] * (3 - dim))
    problem = DiffusionProblem(x=x, kind=kind.astype(np.int32), k=k, c0=c0, g_steady=g_steady, g_decay=g_decay,
                               decay_rate=decay_rate, mirror=mirror, offset=offset, source=np.zeros(len(x)), dx=dx, h=h,
                               kernel=p["kernel"], dim=dim, lo=lo, hi=hi, periodic=periodic, layer=layers * dx)
    return problem, exact, t_end


def error(p: dict, device="cpu") -> dict:
    """Solve the case and compare with its analytic solution: relative L2 error at t_end (or steady)."""
    problem, exact, t_end = build(p)
    res = solve(problem, device=device, t_end=t_end, steady_tol=None if t_end else 1e-7, dt=p["dt"],
                renormalise=p["renormalise"])
    res["l2_error"] = relative_l2(res["c"], exact(res["x"], res["time"]))
    return res


def runner(p: dict, *, out_dir: str, device, log=print):
    """``warpsph run nonlocal_diffusion``: writes DIR/nonlocal_diffusion.h5 with the field and error."""
    res = error(p, device)
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "nonlocal_diffusion.h5")
    with h5py.File(path + ".tmp", "w") as f:
        f.attrs["json"] = json.dumps(p, sort_keys=True)
        for key in ("x", "c"):
            f[key] = res[key]
        for key in ("time", "steps", "wall_time", "l2_error"):
            f.attrs[key] = res[key]
    os.replace(path + ".tmp", path)
    log(f"nonlocal_diffusion {p['case']} on the {p['geometry']}: {res['steps']} steps to t = {res['time']:.4g} s "
        f"in {res['wall_time']:.2f} s; relative L2 error {res['l2_error']:.3e}")
    return path, {"l2_error": res["l2_error"], "time": res["time"]}


def check(p: dict, results: dict) -> list:
    """The error against MARGIN x the stored one at the finest stored resolution at or below
    n_across (none where the case has none)."""
    stored = {n: e for n, e in STORED_ERRORS.get((p["case"], p["geometry"]), {}).items() if n <= p["n_across"]}
    if not stored:
        return []
    n = max(stored)
    return [Check(f"relative L2 error at t = {results['time']:.4g} s", results["l2_error"], MARGIN * stored[n],
                  f"the analytic solution of the {p['case']} case on the {p['geometry']} (bound {MARGIN:g} x its error "
                  f"at {n} across on the lattice, quintic h = 1.5 dx)")]


NONLOCAL_DIFFUSION = Scenario("nonlocal_diffusion", "nonlocal diffusion with Dirichlet/Neumann volume constraints",
                              PARAMS, setup=None, check=check, runner=runner)
