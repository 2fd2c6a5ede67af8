"""Nonlocal diffusion problems with Dirichlet and Neumann volume constraints (kernels.nonlocal_diffusion).

A ``DiffusionProblem`` holds fixed particles: the interior Omega, a Dirichlet layer Gamma_d with
c = g(x, t) = g_steady(x) + exp(-lambda t) g_decay(x), and a Neumann layer Gamma_n whose values
are mirror images of the interior plus the imposed normal derivative's share, each layer as thick
as the support.
``solve`` integrates dc/dt = L c + s by explicit Euler (dt below the diffusive limit) to a time
or to a steady state and returns the interior field.
"""

from dataclasses import dataclass
from functools import cache
import time

import numpy as np
import warp as wp

from warpsph.kernels import nonlocal_diffusion as nd
from warpsph.kernels.geometry import PeriodicBox
from warpsph.kernels.integrate import advance_clock
from warpsph.kernels.nonlocal_diffusion import DIRICHLET, INTERIOR
from warpsph.kernels.passes import PassTypes, neighbour_pass, particle_pass, result_of, structure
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


ARRAYS = {"x": wp.vec3, "kind": wp.int32, "k": float, "c": float, "mirror": wp.int32, "offset": float,
          "source": float, "dcdt": float, "g_steady": float, "g_decay": float}


@cache
def kernels(kernel: str) -> tuple:
    """(types, rate, moment, clock, update) for the smoothing kernel ``kernel``."""
    module = f"warpsph_nonlocal_{kernel}"
    types = PassTypes(Particles=structure("DiffusionParticles", {k: wp.array(dtype=t) for k, t in ARRAYS.items()}),
                      Constants=structure("DiffusionConstants", {
                          "kernel": get_kernel(kernel).Constants, "box": PeriodicBox,
                          "volume": float,  # particle volume Delta^d [m^d]
                          "scale": float,  # renormalisation of the operator
                          "dim": float, "decay_rate": float}),  # lambda [1/s] of the Dirichlet data
                      Control=structure("DiffusionControl", {"dt": wp.array(dtype=float),
                                                             "step": wp.array(dtype=wp.int32)}))

    def neighbours(name, begin, pair, finish):
        return neighbour_pass(module=module, name=name, types=types, select=nd.interior, begin=begin, pair=pair,
                              finish=finish)

    return (types, neighbours("rate", nd.rate_begin, nd.rate_pair, nd.rate_finish),
            neighbours("moment", nd.moment_begin, nd.moment_pair, nd.moment_finish),
            particle_pass(module=module, name="clock", types=types, update=advance_clock),
            particle_pass(module=module, name="update", types=types, update=nd.update))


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
    n = len(p.x)
    types, rate_kernel, moment_kernel, clock_kernel, update_kernel = kernels(p.kernel)
    host = {"x": p.x.astype(np.float32), "kind": p.kind, "k": p.k, "c": np.where(p.kind == DIRICHLET,
                                                                                 p.g_steady + p.g_decay, p.c0),
            "mirror": p.mirror, "offset": p.offset, "source": p.source, "dcdt": np.zeros(n), "g_steady": p.g_steady,
            "g_decay": p.g_decay}
    s = types.Particles()
    for name, dtype in ARRAYS.items():
        setattr(s, name, wp.array(np.ascontiguousarray(host[name]), dtype=dtype, device=device))
    m = types.Constants()
    m.kernel = kern.constants(p.dim, p.h)
    m.box = make_box(p.lo, p.hi, p.periodic)
    m.volume, m.scale, m.dim, m.decay_rate = p.dx**p.dim, 1.0, float(p.dim), p.decay_rate
    grid = NeighbourGrid(lo=p.lo, hi=p.hi, periodic=p.periodic, radius=m.kernel.support * (1 + 1e-6), count=n,
                         dim=p.dim, device=device)
    verlet = VerletList(grid, m.box, n)
    verlet.build(s.x, wp.empty_like(s.x))
    nl = verlet.struct()
    dt = dt if dt > 0 else limit
    if t_end is not None:
        steps = max(1, int(np.ceil(t_end / dt * (1 - 1e-12))))
        dt = t_end / steps
    else:
        steps = max_steps
    c = types.Control()
    c.dt = wp.full(1, dt, dtype=float, device=device)
    c.step = wp.zeros(1, dtype=wp.int32, device=device)
    if renormalise:  # make the operator's second moment exact on the particles (interior median)
        moment = wp.zeros(n, dtype=float, device=device)
        wp.launch(moment_kernel, dim=n, inputs=[nl, s, m, c, result_of(moment)], device=device)
        m.scale = 1.0 / float(np.median(moment.numpy()[p.kind == INTERIOR]))
    no_out = result_of(wp.empty(0, dtype=float, device=device))
    plan = [wp.launch(rate_kernel, dim=n, inputs=[nl, s, m, c, no_out], device=device, record_cmd=True),
            wp.launch(clock_kernel, dim=1, inputs=[s, m, c], device=device, record_cmd=True),
            wp.launch(update_kernel, dim=n, inputs=[s, m, c], device=device, record_cmd=True)]
    t_diff = 1.0 / float(p.k.min())
    interior = p.kind == INTERIOR
    dcdt, conc = s.dcdt, s.c
    t0 = time.perf_counter()
    k = 0
    residuals = []
    for k in range(1, steps + 1):
        for cmd in plan:
            cmd.launch()
        if steady_tol is not None and k % STEADY_CHECK == 0:
            r = np.abs(dcdt.numpy()[interior]).max()
            if not np.isfinite(r):
                raise FloatingPointError(f"nonlocal diffusion diverged by step {k}")
            residuals.append(r)
            converged = r * t_diff < steady_tol * np.abs(conc.numpy()[interior]).max()
            # or float32 round-off reached: the residual stopped falling (by 1% over 5 checks)
            stalled = len(residuals) > 5 and residuals[-1] > 0.99 * residuals[-6]
            if converged or stalled:
                break
    wp.synchronize_device(device)
    wall = time.perf_counter() - t0
    out = conc.numpy()[interior].astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise FloatingPointError("nonlocal diffusion produced non-finite values")
    return {"c": out, "x": p.x[interior], "time": k * dt, "steps": k, "wall_time": wall, "dt": dt}
