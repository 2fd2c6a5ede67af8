"""Solute at solid walls: a body that holds its concentration C_w (the seed's nonlocal Dirichlet
volume constraint, Du, Lehoucq and Tartakovsky 2015) or passes no flux (Neumann).

The Dirichlet layer is the body's solid particles within the kernel's reach. Its data are the odd
extension of the fluid's C through the wall plane, taken pair by pair as the walls term takes the
velocity's ghost: solid particle j seen from fluid particle i holds c_j = C_w - (d_j / d_i)
(c_i - C_w) (d_i, d_j their distances to j's tangent plane), exact for a profile linear across the
wall, so the diffusion's pair flux -kappa_ij (c_i - c_j) is -kappa_ij (1 + d_j / d_i) (c_i - C_w).
A body not held passes no flux: its pairs drop out of the diffusion, the even extension c_j = c_i,
and sum_i m_i C_i is conserved exactly. With the random flux, each wall pair takes its noise
sqrt(2 m0 C(1 - C) kappa_w / dt) xi_ij (xi_ij's solute number, which the wall friction leaves
unused), so the solute next to the wall keeps its equilibrium variance. The explicit rate
sum kappa_w dt / m_i is capped as the wall friction's is (warpsph.terms.walls.rate_cap), the noise
with it: only fluid particles much closer than a spacing to the wall reach the cap."""

from dataclasses import dataclass
from functools import cache
from typing import Any
import math

import numpy as np
import warp as wp

from warpsph.kernels.fluid import ghost_friction_ratio, pair_conductance
from warpsph.kernels.solute import random_wall_flux
from warpsph.params import ParameterError
from warpsph.terms.base import Hooks, Term, register
from warpsph.terms.viscosity import ETA2
from warpsph.terms.walls import WALL_DMIN, rate_cap

NOT_HELD = -1.0  # body_concentration of a body that passes no flux


@wp.struct
class SoluteWallConstants:
    body_concentration: wp.array(dtype=float)  # per body: C_w, or NOT_HELD
    diffusivity: float  # D [m^2/s]
    eta2: float  # regulariser of 1 / r_ij^2 [m^2]
    dmin: float  # smallest fluid-wall distance of the ghost [m]
    solute_mass: float  # m0 [kg] (the random flux's; 0 without it)


@cache
def solute_wall_hooks(thermal: bool) -> Hooks:
    """The force-pass hooks of the held walls; with ``thermal``, the wall pairs' random flux."""
    sums = {"solute_wall_rate": float,  # sum_j kappa_w,ij over held solid neighbours [kg/s]
            "solute_wall_flow": float}  # ... times C_w [kg/s]
    if thermal:
        sums["solute_wall_noise"] = float  # sum_j (m0 C(1 - C) kappa_w,ij)^(1/2) xi_ij [kg/s^(1/2)]

    @wp.func(name=f"solute_wall_pair_{int(thermal)}")
    def pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
        if pair.solid:
            k = constants.solute_walls
            j = pair.j
            c_wall = k.body_concentration[particles.body[j]]
            if c_wall != NOT_HELD:
                d_j = particles.wall_depth[j]
                d_i = wp.max(wp.dot(pair.r_ij, particles.wall_normal[j]) - d_j, k.dmin)
                kappa = ghost_friction_ratio(d_i, d_j) * pair_conductance(
                    k.diffusivity, sums.rho_i, sums.rho_i, sums.inv_ni, pair.inv_nj, pair.r_ij, pair.grad_w, k.eta2)
                sums.solute_wall_rate += kappa
                sums.solute_wall_flow += kappa * c_wall
                if wp.static(thermal):
                    sums.solute_wall_noise += random_wall_flux(kappa, k.solute_mass, sums.c_i, c_wall) * pair.xi[3]
        return sums

    @wp.func(name=f"solute_wall_finish_{int(thermal)}")
    def finish(sums: Any, i: int, particles: Any, constants: Any, control: Any):
        # after the diffusion's finish: dC_i/dt += (-(K_i C_i - F_i) + noise) / m_i, K_i dt / m_i capped
        dt = control.dt[0]
        cap = rate_cap(sums.solute_wall_rate, sums.inv_mi, dt)
        flux = cap * (sums.solute_wall_flow - sums.solute_wall_rate * sums.c_i)
        if wp.static(thermal):
            flux += wp.sqrt(2.0 * cap / dt) * sums.solute_wall_noise
        particles.dcdt[i] = particles.dcdt[i] + flux * sums.inv_mi
        return sums

    return Hooks(sums=sums, pair=pair, finish=finish)


@register
@dataclass(frozen=True)
class SoluteWalls(Term):
    """Bodies of the walls term that hold a solute concentration: ``held``, ((body name, C_w), ...);
    the other bodies pass no flux. Its inputs: the bodies, D, and the random flux's m0."""

    name = "solute_walls"
    requires = ("diffusion", "walls")
    inputs = {"bodies": "walls.bodies", "diffusivity": "diffusion.diffusivity",
              "solute_mass": "random_flux.solute_mass"}
    Constants = SoluteWallConstants

    held: tuple = ()  # ((body name, C_w), ...)

    def key(self, model) -> tuple:
        return (model.inputs(self)["solute_mass"] is not None,)

    def check(self, model):
        names = [b.name for b in model.inputs(self)["bodies"]]
        seen = set()
        for name, c in self.held:
            if name not in names:
                raise ParameterError(f"solute wall {name!r}: no such body; allowed: {', '.join(map(repr, names))}")
            if name in seen:
                raise ParameterError(f"solute wall {name!r} is held twice; allowed: one concentration a body")
            seen.add(name)
            if not (math.isfinite(c) and 0.0 <= c <= 1.0):
                raise ParameterError(f"solute wall {name!r}: concentration C_w = {c!r} is not allowed: a mass "
                                     "fraction, 0 <= C_w <= 1")

    def concentrations(self, model) -> np.ndarray:
        """C_w of each body of the walls (NOT_HELD where it passes no flux)."""
        held = dict(self.held)
        return np.array([held.get(b.name, NOT_HELD) for b in model.inputs(self)["bodies"]] or [NOT_HELD])

    def constants(self, model, device):
        inputs = model.inputs(self)
        k = SoluteWallConstants()
        k.body_concentration = wp.array(self.concentrations(model).astype(np.float32), dtype=float, device=device)
        k.diffusivity = inputs["diffusivity"]
        k.eta2 = ETA2 * model.fluid.h ** 2
        k.dmin = WALL_DMIN * model.fluid.dx
        k.solute_mass = inputs["solute_mass"] or 0.0
        return k

    def hooks(self, model) -> Hooks:
        return solute_wall_hooks(*self.key(model))
