"""Nonlocal diffusion problems with Dirichlet and Neumann volume constraints (kernels.nonlocal_diffusion).

A ``DiffusionProblem`` holds fixed particles: the interior Omega, a Dirichlet layer Gamma_d with
c = g(x, t) = g_steady(x) + exp(-lambda t) g_decay(x), and a Neumann layer Gamma_n whose values
are mirror images of the interior plus the imposed normal derivative's share, each layer as thick
as the support.
``solve`` integrates dc/dt = L c + s by explicit Euler (dt below the diffusive limit) to a time
or to a steady state and returns the interior field.
"""

from dataclasses import dataclass
import time

import numpy as np
import warp as wp

from warpsph.kernels.nonlocal_diffusion import DIRICHLET, INTERIOR, euler_step, make_nonlocal_kernels
from warpsph.kernels.smoothing import get_kernel
from warpsph.neighbours import NeighbourGrid, VerletList, make_box
from warpsph.params import ParameterError

CFL_DIFFUSIVE = 0.1  # dt <= 0.1 h^2 / k_max (explicit Euler on the Brookshaw operator)
STEADY_CHECK = 200  # steps between checks of the steady-state residual


@dataclass
class DiffusionProblem:
    """Particles and data of one nonlocal diffusion problem (host arrays, SI units)."""

    x: np.ndarray  # (N, 3) positions [m]
    kind: np.ndarray  # INTERIOR, DIRICHLET or NEUMANN
    k: np.ndarray  # diffusion coefficient at each particle [m^2/s]
    c0: np.ndarray  # initial field (interior)
    g_steady: np.ndarray  # Dirichlet values: g = g_steady + exp(-decay_rate t) g_decay
    g_decay: np.ndarray
    decay_rate: float  # lambda [1/s]
    mirror: np.ndarray  # Neumann layer: index of the particle at the mirror image across the face (else 0)
    offset: np.ndarray  # Neumann layer: f n . (x_j - x_mirror), the imposed flux's share of c_j
    source: np.ndarray  # s(x) [1/s]
    dx: float  # particle spacing Delta [m]
    h: float  # smoothing length [m]
    kernel: str
    dim: int
    lo: tuple
    hi: tuple
    periodic: tuple
    layer: float  # thickness of the boundary layers [m]

    def check(self):
        """Bad input stops here: a layer thinner than the support, k <= 0."""
        support = get_kernel(self.kernel).support(self.h)
        if self.layer < support * (1 - 1e-9) and np.any(self.kind != INTERIOR):
            raise ParameterError(f"boundary layer thickness {self.layer:.4g} m is thinner than the kernel support "
                                 f"{support:.4g} m; allowed: at least the support (the volume constraint needs it)")
        if np.any(~(self.k > 0)):
            bad = int(np.nonzero(~(self.k > 0))[0][0])
            raise ParameterError(f"diffusion coefficient k = {self.k[bad]:g} m^2/s at particle {bad}; allowed: k > 0")

    def dt_limit(self) -> float:
        return CFL_DIFFUSIVE * self.h**2 / float(self.k.max())


def solve(p: DiffusionProblem, *, device, t_end: float | None = None, steady_tol: float | None = None,
          dt: float = 0.0, renormalise: bool = False, max_steps: int = 10**7) -> dict:
    """Integrate to ``t_end`` [s], or to a steady state: until max |dc/dt| < steady_tol max |c| / t_diff
    (t_diff the diffusion time of the unit length) or until float32 round-off stops the residual
    falling. Returns c of the interior particles, time, steps, wall time."""
    p.check()
    limit = p.dt_limit()
    if dt > limit:
        raise ParameterError(f"dt = {dt:g} s is above the diffusive stability limit {limit:.4g} s "
                             f"(0.1 h^2 / k_max); allowed: 0 < dt <= {limit:.4g} s")
    kern = get_kernel(p.kernel)
    support = kern.support(p.h)
    n = len(p.x)
    arr = lambda a, t=float: wp.array(np.ascontiguousarray(a), dtype=t, device=device)  # noqa: E731
    x = arr(p.x.astype(np.float32), wp.vec3)
    box = make_box(p.lo, p.hi, p.periodic)
    grid = NeighbourGrid(lo=p.lo, hi=p.hi, periodic=p.periodic, radius=support * (1 + 1e-6), count=n, dim=p.dim,
                         device=device)
    verlet = VerletList(grid, box, n)
    verlet.build(x, wp.empty_like(x))
    rate_kernel, moment_kernel = make_nonlocal_kernels(shape=kern.shape, shape_dq=kern.shape_dq)
    volume = p.dx**p.dim
    w_norm = kern.norm(p.dim, p.h)
    scale = 1.0
    if renormalise:  # make the operator's second moment exact on the particles (interior median)
        moment = wp.zeros(n, dtype=float, device=device)
        wp.launch(moment_kernel, dim=n, inputs=[verlet.nbr, verlet.count, x, box, support, w_norm, volume,
                                                float(p.dim), moment], device=device)
        scale = 1.0 / float(np.median(moment.numpy()[p.kind == INTERIOR]))
    kind = arr(p.kind, wp.int32)
    c = arr(np.where(p.kind == DIRICHLET, p.g_steady + p.g_decay, p.c0))
    dcdt = wp.zeros(n, dtype=float, device=device)
    rate = wp.launch(rate_kernel, dim=n, device=device, record_cmd=True,
                     inputs=[verlet.nbr, verlet.count, x, kind, arr(p.k), c, arr(p.mirror, wp.int32), arr(p.offset),
                             arr(p.source), box, support, w_norm, volume, scale, dcdt])
    dt = dt if dt > 0 else limit
    if t_end is not None:
        steps = max(1, int(np.ceil(t_end / dt * (1 - 1e-12))))
        dt = t_end / steps
    else:
        steps = max_steps
    step = wp.launch(euler_step, dim=n, device=device, record_cmd=True,
                     inputs=[c, dcdt, kind, arr(p.g_steady), arr(p.g_decay), p.decay_rate, 0.0, dt])
    t_diff = 1.0 / float(p.k.min())
    interior = p.kind == INTERIOR
    t0 = time.perf_counter()
    k = 0
    residuals = []
    for k in range(1, steps + 1):
        rate.launch()
        step.set_param_by_name("t_new", k * dt)
        step.launch()
        if steady_tol is not None and k % STEADY_CHECK == 0:
            r = np.abs(dcdt.numpy()[interior]).max()
            if not np.isfinite(r):
                raise FloatingPointError(f"nonlocal diffusion diverged by step {k}")
            residuals.append(r)
            converged = r * t_diff < steady_tol * np.abs(c.numpy()[interior]).max()
            # or float32 round-off reached: the residual stopped falling (by 1% over 5 checks)
            stalled = len(residuals) > 5 and residuals[-1] > 0.99 * residuals[-6]
            if converged or stalled:
                break
    wp.synchronize_device(device)
    wall = time.perf_counter() - t0
    out = c.numpy()[interior].astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise FloatingPointError("nonlocal diffusion produced non-finite values")
    return {"c": out, "x": p.x[interior], "time": k * dt, "steps": k, "wall_time": wall, "dt": dt}
