"""Viscosity as a pair friction (seed, nonlocal momentum equation, viscous term in Morris's 1997
form): F_ij = -gamma_ij (v_i - v_j), gamma_ij = -2 mu (r_ij . grad W_ij) / ((r_ij^2 + eta^2) n_i n_j).

Its continuum limit is mu lap v, and its traction on a wall mu (n . grad) v: right for a plane
shear, not for a turning cylinder (5/8 of the torque of a Couette cylinder at a / R = 1/2). The
``central`` form acts along the pair, F_ij = -(d + 2) gamma_ij (v_ij . e_ij) e_ij (Espanol and
Revenga 2003; Monaghan's 2 (d + 2)): its limit is mu lap v + 2 mu grad div v, the divergence of the
symmetric stress mu (grad v + grad v^T) with a bulk viscosity mu (1 + 2 / d), so its traction and
torque are the physical ones and angular momentum is conserved pair by pair.

Each fluid phase has mu_k = rho0_k nu_k (nu_k its own, warpsph.model.Phase.nu, or the term's nu),
and a pair of two phases the harmonic mean 2 mu_a mu_b / (mu_a + mu_b) (Morris 2000; Hu and Adams
2006): across a flat interface the pair's friction is then that of two half-gaps in series, so
the shear stress is continuous there (the mean of the two would carry the larger viscosity's
stress into the other fluid). That is compiled in only when the phases' mu differ; a fluid-solid
pair takes the fluid particle's mu, as does its random partner (the same gamma_ij). The viscosity
is renormalised on the initial lattice so that the operator's Laplacian is exact there (``renormalise``): the
seed's quadrature error C2 (Delta/h) vanishes on a lattice.
"""

from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
import warp as wp

from warpsph.kernels.fluid import along_pair, pair_friction, pair_viscosity
from warpsph.kernels.passes import fluid_particles, neighbour_n
from warpsph.kernels.smoothing import kernel_gradient
from warpsph.params import ParameterError
from warpsph.terms.base import At, Hooks, Stage, Term, register

CFL_VISCOUS = 0.125  # dt <= 0.125 h^2 / nu (Morris et al. 1997)
ETA2 = 1e-4  # regulariser of 1 / r_ij^2: eta^2 = 1e-4 h^2 (eta = 0.01 h)


@wp.struct
class ViscosityConstants:
    mu: float  # dynamic viscosity [Pa s] (after the renormalisation)
    nu: float  # kinematic viscosity [m^2/s]
    eta2: float  # viscous regulariser eta^2 [m^2]
    dim: float  # spatial dimension (the moment pass)
    phase_mu: wp.array(dtype=float)  # dynamic viscosity of each phase [Pa s] (after the renormalisation)


@cache
def friction(phases: bool, central: bool):
    """The ``prepare`` hook: gamma_ij, with one viscosity or with each phase's; of the central
    form, (d + 2) gamma_ij, its friction along the pair."""

    @wp.func(name=f"viscous_friction_{'phases' if phases else 'one'}_{int(central)}")
    def viscous_friction(pair: Any, sums: Any, particles: Any, constants: Any, control: Any):
        mu = constants.viscosity.mu
        if wp.static(phases):
            mu = constants.viscosity.phase_mu[sums.phase_i]
            if not pair.solid:
                mu = pair_viscosity(mu, constants.viscosity.phase_mu[particles.phase[pair.j]])
        pair.gamma = pair_friction(mu, sums.inv_ni, pair.inv_nj, pair.r_ij, pair.grad_w, constants.viscosity.eta2)
        if wp.static(central):
            pair.gamma *= constants.viscosity.dim + 2.0
        return pair

    return viscous_friction


@cache
def viscous_force(central: bool):
    """The ``pair`` hook: -gamma_ij v_ij, or of the central form -gamma_ij (v_ij . e_ij) e_ij."""

    @wp.func(name=f"viscous_pair_{int(central)}")
    def viscous_pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
        if wp.static(central):
            sums.force -= pair.gamma * along_pair(pair.v_ij, pair.r_ij)
        else:
            sums.force -= pair.gamma * pair.v_ij
        return sums

    return viscous_pair


@wp.func
def moment_begin(i: int, particles: Any, constants: Any, control: Any):
    return float(0.0)


@wp.func
def moment_term(i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any) -> float:
    """-(r_ij . grad W_ij) r_ij^2 / ((r_ij^2 + eta^2) n_j) >= 0 (a wall particle has i's n)."""
    r2 = r * r
    nj = particles.n[i]
    if constants.phase_solid[particles.phase[j]] == 0:
        nj = neighbour_n(particles, j)
    return -wp.dot(r_ij, kernel_gradient(r_ij, r, constants.kernel)) * r2 / ((r2 + constants.viscosity.eta2) * nj)


@wp.func
def moment_pair(sums: float, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any, control: Any):
    # (1/d) sum_j of moment_term: 1 for exact quadrature, so that the viscous operator's Laplacian is exact on
    # quadratic fields
    return sums + moment_term(i, j, r_ij, r, particles, constants)


@wp.func
def moment_finish(sums: float, i: int, particles: Any, constants: Any, control: Any, out: Any):
    out.values[i] = sums / constants.viscosity.dim


@wp.func
def central_moment_begin(i: int, particles: Any, constants: Any, control: Any):
    return wp.vec3(0.0)


@wp.func
def central_moment_pair(sums: wp.vec3, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any,
                        control: Any):
    # in 2D (sum t, sum t cos 4 phi, sum t sin 4 phi) of the moment terms t; in 3D sum t d (d + 2) times the
    # mean of e_a^2 e_b^2 over the pairs of axes a < b
    t = moment_term(i, j, r_ij, r, particles, constants)
    e = r_ij / r
    if constants.viscosity.dim == 2.0:
        c2 = e[0] * e[0] - e[1] * e[1]
        s2 = 2.0 * e[0] * e[1]
        return sums + t * wp.vec3(1.0, c2 * c2 - s2 * s2, 2.0 * s2 * c2)
    e2 = wp.cw_mul(e, e)
    return sums + wp.vec3(5.0 * (e2[0] * e2[1] + e2[1] * e2[2] + e2[2] * e2[0]) * t, 0.0, 0.0)


@wp.func
def central_moment_finish(sums: wp.vec3, i: int, particles: Any, constants: Any, control: Any, out: Any):
    # the shear viscosity of the central form along the lattice's own axes over mu: in 2D those of the
    # neighbourhood's fourth moment, (sum t - |sum t exp(4 i phi)|) / d; in 3D the coordinate axes (a cubic lattice)
    out.values[i] = (sums[0] - wp.sqrt(sums[1] * sums[1] + sums[2] * sums[2])) / constants.viscosity.dim


@register
@dataclass(frozen=True)
class Viscosity(Term):
    """The viscous pair friction; its random partner is warpsph.terms.random_stress."""

    name = "viscosity"
    Constants = ViscosityConstants

    nu: float = 0.0  # kinematic viscosity [m^2/s]
    renormalise: bool = True  # scale mu so that the viscous Laplacian is exact on the initial lattice
    central: bool = False  # the central form (along r_ij: the symmetric stress) rather than Morris's

    def key(self, model) -> tuple:
        return (phase_dependent(model.fluid, self.nu), self.central)

    def check(self, model):
        if not self.nu > 0:
            raise ParameterError(f"parameter 'nu' = {self.nu!r} m^2/s is not allowed: must be > 0 (leave the "
                                 "viscosity term out for an inviscid fluid)")
        for ph in model.fluid.phases:
            if ph.nu is not None and not (ph.nu > 0 and np.isfinite(ph.nu)):
                raise ParameterError(f"viscosity of phase {ph.name!r}: nu = {ph.nu!r} m^2/s is not allowed: must be "
                                     "> 0 and finite")

    def dt_limits(self, model) -> dict:
        return {"viscous": CFL_VISCOUS * model.fluid.h ** 2 / float(model.fluid.viscosities(self.nu).max())}

    def constants(self, model, device):
        f = model.fluid
        k = ViscosityConstants()
        k.mu = f.rho0 * self.nu
        k.nu = self.nu
        k.eta2 = ETA2 * f.h ** 2
        k.dim = float(f.dim)
        k.phase_mu = wp.array((f.densities() * model.fluid.viscosities(self.nu)).astype(np.float32), dtype=float, device=device)
        return k

    def hooks(self, model) -> Hooks:
        return Hooks(pair_fields={"gamma": float}, prepare=friction(phase_dependent(model.fluid, self.nu), self.central),
                     pair=viscous_force(self.central))

    def stages(self, model) -> tuple:
        if not self.renormalise:
            return ()
        hooks = ((fluid_particles, central_moment_begin, central_moment_pair, central_moment_finish) if self.central
                 else (fluid_particles, moment_begin, moment_pair, moment_finish))
        return (Stage(At.CALIBRATE, "moment", "neighbours", hooks),)

    def measure(self, results: dict, fluid: np.ndarray) -> dict:
        """The median over fluid particles of the viscous operator's second moment on the current
        (initial) lattice (of the central form, its shear viscosity along the lattice's axes): 1 when
        the particles' quadrature is exact (its error is the seed's C2 (Delta/h) term on a lattice)."""
        return {} if not self.renormalise else {"viscous_moment": float(np.median(results["moment"][fluid]))}

    def calibrate(self, k: ViscosityConstants, model, values: dict):
        """mu = rho0 nu / moment and mu_k = rho0_k nu_k / moment: the viscous Laplacian is exact on the
        initial lattice."""
        moment = values.get("viscous_moment", 1.0)
        k.mu = model.fluid.rho0 * self.nu / moment
        k.phase_mu.assign((model.fluid.densities() * model.fluid.viscosities(self.nu) / moment).astype(np.float32))


def phase_dependent(fluid, nu: float) -> bool:
    """Fluid phases of different dynamic viscosity rho0_k nu_k (``nu``: the term's)."""
    mu = fluid.densities() * fluid.viscosities(nu)
    return len(set(mu[fluid.solid() == 0])) > 1
