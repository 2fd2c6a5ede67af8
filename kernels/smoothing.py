"""Smoothing kernels W(r, h) and their radial derivatives.

Convention (used everywhere in warpsph): ``h`` is the *smoothing length*; a kernel's support
radius is ``r_c = kappa * h`` with ``kappa = 2`` for Wendland C2 and ``kappa = 3`` for the
quintic spline. The seed writes h for the support radius: its h is our ``r_c``. The one place
that converts is :meth:`SmoothingKernel.support`.

Each kernel is a dimensionless shape ``f(q)`` of ``q = r / r_c`` in [0, 1], evaluated with its slope
``df/dq`` from the same powers (``kernel_shape``); the normalisation
``W(r) = sigma_d / h^d * f(r / r_c)`` is computed on the host by :meth:`SmoothingKernel.norm`
so that one Warp function serves 2D and 3D.

References: Wendland (1995), Dehnen and Aly (2012) MNRAS 425; Morris, Fox and Zhu (1997)
J. Comput. Phys. 136 (quintic spline).
"""

from dataclasses import dataclass
import math
from typing import Any

import warp as wp

from warpsph.kernels.arithmetic import divide
from warpsph.kernels.passes import structure

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation


@wp.func
def wendland_c2(q: float) -> wp.vec2:
    """Wendland C2 shape f = (1 - q)^4 (1 + 4 q) and its slope df/dq = -20 q (1 - q)^3, q = r / r_c."""
    if q >= 1.0:
        return wp.vec2(0.0, 0.0)
    a = 1.0 - q
    return wp.vec2(a * a * a * a * (1.0 + 4.0 * q), -20.0 * q * a * a * a)


@wp.func
def quintic_spline(q: float) -> wp.vec2:
    """Quintic spline shape f = (3-s)^5 - 6 (2-s)^5 + 15 (1-s)^5 (positive parts), s = 3 q = r / h,
    and its slope df/dq, from the same powers (a part beyond its knot is zero: no branches)."""
    s = 3.0 * q
    f = 0.0
    slope = 0.0
    a = wp.max(3.0 - s, 0.0)
    t = a * a * a * a
    f += t * a
    slope -= t
    a = wp.max(2.0 - s, 0.0)
    t = 6.0 * a * a * a * a
    f -= t * a
    slope += t
    a = wp.max(1.0 - s, 0.0)
    t = 15.0 * a * a * a * a
    f += t * a
    slope -= t
    return wp.vec2(f, 15.0 * slope)


# device constants of a kernel at one smoothing length: one struct type per kernel, so that
# kernel_shape picks the kernel's shape by the type of its argument
KERNEL_CONSTANTS = {"support": float,  # support radius r_c [m]
                    "inv_support": float,  # 1 / r_c [1/m]
                    "w_norm": float,  # sigma_d / h^d [1/m^d]
                    "grad_norm": float}  # w_norm / r_c [1/m^(d+1)]
WendlandC2Constants = structure("WendlandC2Constants", KERNEL_CONSTANTS)
QuinticConstants = structure("QuinticConstants", KERNEL_CONSTANTS)


@wp.func
def kernel_shape(r: float, k: WendlandC2Constants) -> wp.vec2:
    """(f, df/dq) of the kernel's shape at q = r / r_c (the kernel picked by the type of k)."""
    return wendland_c2(r * k.inv_support)


@wp.func
def kernel_shape(r: float, k: QuinticConstants) -> wp.vec2:  # noqa: F811 (an overload)
    return quintic_spline(r * k.inv_support)


@wp.func
def value_of(shape: wp.vec2, k: Any) -> float:
    """W(r) = w_norm f(r / r_c) [1/m^d] from the shape at r (kernel_shape)."""
    return k.w_norm * shape[0]


@wp.func
def gradient_of(shape: wp.vec2, r_ij: wp.vec3, r: float, k: Any) -> wp.vec3:
    """grad W(r_ij) = (w_norm / r_c) f'(r / r_c) r_ij / r taken at x_i, r_ij = x_i - x_j, r = |r_ij|
    [1/m^(d+1)], from the shape at r (kernel_shape), with one division per pair."""
    return (divide(k.grad_norm, r) * shape[1]) * r_ij


@wp.func
def kernel_value(r: float, k: Any) -> float:
    """W(r) [1/m^d]."""
    return value_of(kernel_shape(r, k), k)


@wp.func
def kernel_gradient(r_ij: wp.vec3, r: float, k: Any) -> wp.vec3:
    """grad W(r_ij) at x_i [1/m^(d+1)]."""
    return gradient_of(kernel_shape(r, k), r_ij, r, k)


@dataclass(frozen=True)
class SmoothingKernel:
    """A smoothing kernel: shape functions and host-side normalisation."""

    name: str
    kappa: float  # support radius / smoothing length
    sigma2: float  # W = sigma_d / h^d * f(q) in 2D
    sigma3: float  # ... in 3D
    shape: object  # wp.func q -> (f(q), df/dq)
    Constants: object  # struct type of its device constants (KERNEL_CONSTANTS)

    def support(self, h: float) -> float:
        """Support radius r_c [m] for smoothing length h [m] (the seed's h)."""
        return self.kappa * h

    def norm(self, dim: int, h: float) -> float:
        """Normalisation sigma_d / h^d [1/m^d]."""
        return (self.sigma2 if dim == 2 else self.sigma3) / h**dim

    def constants(self, dim: int, h: float):
        """The device constants in ``dim`` dimensions at smoothing length h [m]."""
        k = self.Constants()
        k.support = self.support(h)
        k.inv_support = 1.0 / k.support
        k.w_norm = self.norm(dim, h)
        k.grad_norm = k.w_norm / k.support
        return k


KERNELS = {
    # Dehnen and Aly 2012, table 1, with r_c = 2 h: 7/(pi r_c^2) and 21/(2 pi r_c^3)
    "wendland_c2": SmoothingKernel("wendland_c2", 2.0, 7.0 / (4.0 * math.pi), 21.0 / (16.0 * math.pi),
                                   wendland_c2, WendlandC2Constants),
    # Morris et al. 1997: 7/(478 pi h^2) and 1/(120 pi h^3)
    "quintic": SmoothingKernel("quintic", 3.0, 7.0 / (478.0 * math.pi), 1.0 / (120.0 * math.pi),
                               quintic_spline, QuinticConstants),
}


def get_kernel(name: str) -> SmoothingKernel:
    """The smoothing kernel called ``name``; a clear error names the ones there are."""
    try:
        return KERNELS[name]
    except KeyError:
        raise ValueError(f"kernel={name!r} is not a smoothing kernel; allowed: {sorted(KERNELS)}") from None
