"""Solids: particles of fixed or moving bodies (warpsph.geometry), each carrying the
tangent plane of its body's surface, its outward normal n_j and its depth d_j below the surface.

Seen from fluid particle i, a solid particle j has i's number density and the fluid's pressure
extrapolated into the solid (Adami, Hu and Adams 2012: a pass over the solid particles after the
density pass). Its velocity is a ghost mirrored through j's tangent plane (Morris et al. 1997),
exact for a quadratic profile whose curvature is fixed by the momentum balance at the wall,
nu u'' = -(g - a_j)_t (g the body force, a_j the body's acceleration); d_i is the distance of i
to that plane. Written as a pair friction, it pulls v_i to a reference velocity v_ref,ij (the
body's velocity V_j less the curvature term) with gamma_ij (1 + d_j / d_i): exact for any d_i,
and stiff as d_i -> 0 (a lattice cut by a curved or tilted wall leaves fluid particles at any
distance). So the force pass sums, for each fluid particle, the rate r_i = sum_j gamma_ij
(1 + d_j / d_i) / m_i and the mean reference velocity, and gives the friction as the
acceleration -r_i (v_i - v_ref,i) with its noise sqrt(2 kB T r_i / (m_i dt)) zeta_i, zeta_i made
of the pair noise keyed like the fluid pairs: with the velocity Verlet kicks this keeps the
velocity at whole steps at kB T / m_i exactly, as the random stress does for the fluid pairs, so
the Gibbs state at kB T is stationary next to walls of any shape. Explicit friction is stable
while r_i dt < 2 (with the fluid's own friction, less): r_i dt is capped at WALL_RATE_CAP, which
only the particles closer than about a tenth of a spacing to a wall reach, so that they follow
the wall a little more loosely than their ghost says. Solid particles move with their body,
never under the fluid's forces; the reaction is the force on the body (Solver.body_forces).
A body with a slip length (``Body.slip``) is a Navier wall instead on the tangential velocity
(warpsph.terms.navier_slip); its normal velocity keeps the ghost.

A body's velocity is constant (its particles start with it) or a function of time: then the
host sets, before each step, the body's velocity at the middle of the step (for the drift) and
at its end, and the acceleration there (for the ghost and the pressure), in ``body_motion``.
A body whose surface moves along itself (``Body.slide``, ``Body.spin``: a belt, a lid, a
cylinder turning about its axis) keeps its particles in place; the fluid sees, in the ghost and
in the pair velocity v_ij, each solid particle's velocity plus the surface's where the pair
crosses the solid particle's tangent plane (``surface_velocity``), at the end of the step. The
ghost's curvature and the wall pressure take the acceleration of the body's translation only: a
surface's own acceleration (the centripetal one of a turning cylinder, rho u^2 / r) is left out
of the extrapolated pressure, a small error where u^2 / r is small beside the viscous stress
(Re << 1).
"""

from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
import warp as wp

from warpsph.engine import fluid_view
from warpsph.kernels.fluid import extrapolated_wall_pressure, ghost_friction_ratio, wall_reference_velocity
from warpsph.kernels.passes import neighbour_p, neighbour_v, neighbour_x, solid_particles
from warpsph.kernels.smoothing import kernel_value
from warpsph.params import ParameterError
from warpsph.terms.base import BODY, SOLID_FORCE, At, Boundary, Field, Hooks, Stage, register
from warpsph.terms.navier_slip import SLIP_FIELDS, inverse_slip, navier_pair

WALL_DMIN = 0.01  # the smallest fluid-wall distance d_i of the ghost, in particle spacings (a floor against 1/0)
WALL_RATE_CAP = 1.0  # the largest wall friction rate r_i dt of a fluid particle (explicit friction: stable below 2)
DRIFT, END, ACCELERATION = 0, 1, 2  # rows of body_motion
SLIDE, SPIN, CENTRE = 0, 1, 2  # rows of body_surface


@wp.struct
class WallConstants:
    dmin: float  # smallest fluid-wall distance used in the ghost [m]
    g: wp.vec3  # body force [m/s^2] (the hydrostatic part of the wall pressure, the ghost's curvature)
    phase_nu: wp.array(dtype=float)  # kinematic viscosity of each phase [m^2/s] (the ghost's curvature)
    body_motion: wp.array2d(dtype=wp.vec3)  # rows DRIFT, END, ACCELERATION; a column per body [m/s, m/s^2]
    body_inv_slip: wp.array(dtype=float)  # per body: 1 / l, l the Navier slip length [1/m] (0: free slip)
    body_surface: wp.array2d(dtype=wp.vec3)  # rows SLIDE [m/s], SPIN [rad/s], CENTRE [m] at the step's end; a column per body
    kT: float  # thermal energy kB T [J] of the friction's noise (the random stress's; 0 without it)


def friction_fields(thermal: bool, slip: bool, central: bool) -> tuple:
    """(sums, pair fields) of the wall friction's hooks (warpsph.terms.Hooks)."""
    # sum_j of the pair frictions [kg/s] (a tensor with slip, the normal part, or of the central form)
    sums = {"wall_rate": wp.mat33 if slip or central else float,
            "wall_flow": wp.vec3}  # ... times v_ref,ij [kg m/s^2]
    if thermal:
        sums["wall_noise"] = wp.vec3  # sum_j of the pair frictions^(1/2) xi_ij [sqrt(kg/s)]
    if slip:  # the tangential friction, capped on its own
        sums.update(wall_rate_t=wp.mat33, wall_flow_t=wp.vec3)
        if thermal:
            sums["wall_noise_t"] = wp.vec3
    pair_fields = {"wall_gamma": float}
    if slip:
        pair_fields.update(wall_n=wp.vec3, wall_di=float, wall_dj=float, wall_inv_slip=float, wall_drive=wp.vec3,
                           wall_t1=wp.vec3, wall_kappa=wp.vec2)
    else:
        pair_fields.update(wall_ratio=float, wall_reference=wp.vec3)
    return sums, pair_fields


@wp.func
def surface_velocity(surface: wp.array2d(dtype=wp.vec3), b: int, cross: wp.vec3, normal: wp.vec3) -> wp.vec3:
    """The velocity [m/s] of body b's surface relative to its particles at ``cross``, where the
    segment from the solid particle j to the fluid particle i crosses j's tangent plane: the
    tangential part of the slide, and spin x (cross - centre). There the ghost V - (d_j / d_i)
    (v_i - V) of a fluid turning with the surface is the turning velocity at x_j itself, so a
    rigid rotation feels no wall friction, as it feels no viscous force in the bulk (the central
    form's torque needs that; taken beside i or at j's own foot point, the ghost shears a rigid
    rotation by Omega r_ij along the wall)."""
    slide = surface[SLIDE, b]
    return slide - wp.dot(slide, normal) * normal + wp.cross(surface[SPIN, b], cross - surface[CENTRE, b])


@cache
def wall_view(moving: bool, slip: bool, sliding: bool):
    """The ``view`` hook: how fluid particle i sees a solid neighbour j (``friction_hooks``)."""

    @wp.func(name=f"wall_view_{int(moving)}{int(slip)}{int(sliding)}")
    def view(pair: Any, sums: Any, particles: Any, constants: Any):
        # a solid neighbour j: i's number density, j's extrapolated pressure, v_i - V_j, the ghost
        j = pair.j
        if constants.phase_solid[particles.phase[j]] != 0:
            normal = particles.wall_normal[j]
            d_j = particles.wall_depth[j]
            d_i = wp.max(wp.dot(pair.r_ij, normal) - d_j, constants.walls.dmin)
            drive = constants.walls.g
            if wp.static(moving):
                drive = drive - constants.walls.body_motion[ACCELERATION, particles.body[j]]
            v_j = neighbour_v(particles, j)  # the velocity the fluid sees: the particle's, and its surface's
            if wp.static(sliding):
                cross = neighbour_x(particles, j) + (d_j / (d_i + d_j)) * pair.r_ij  # where j-i crosses j's tangent plane
                v_j = v_j + surface_velocity(constants.walls.body_surface, particles.body[j], cross, normal)
            if wp.static(not slip):
                pair.wall_ratio = ghost_friction_ratio(d_i, d_j)
                pair.wall_reference = wall_reference_velocity(v_j, d_i, d_j, normal, drive,
                                                              constants.walls.phase_nu[sums.phase_i])
            else:
                pair.wall_n = normal
                pair.wall_di = d_i
                pair.wall_dj = d_j
                pair.wall_inv_slip = constants.walls.body_inv_slip[particles.body[j]]
                pair.wall_t1 = particles.wall_tangent[j]
                pair.wall_kappa = particles.wall_curvature[j]
                pair.wall_drive = drive - wp.dot(drive, normal) * normal
            pair.inv_nj = sums.inv_ni
            pair.p_j = neighbour_p(particles, j)
            pair.v_ij = sums.vi - v_j
            pair.solid = True
        else:
            pair = fluid_view(pair, sums, particles, constants)
        return pair

    return view


@cache
def friction_hooks(moving: bool, thermal: bool, slip: bool, sliding: bool, central: bool) -> Hooks:
    """The force-pass hooks of the wall friction: with ``moving``, the bodies' accelerations enter
    the ghost's curvature; with ``thermal``, the friction's noise is summed; with ``slip``, some
    body has a Navier slip length, and the friction is a tensor (warpsph.terms.navier_slip); with
    ``sliding``, some body's surface moves along itself (``surface_velocity``); with ``central``,
    the viscosity's central form, the pair friction acts along e_ij (the tensor gamma e_ij e_ij)."""
    sums, pair_fields = friction_fields(thermal, slip, central)
    slip_pair = navier_pair(thermal) if slip else None
    tag = f"{int(moving)}{int(thermal)}{int(slip)}{int(sliding)}{int(central)}"
    view = wall_view(moving, slip, sliding)

    @wp.func(name=f"wall_friction_{tag}")
    def prepare(pair: Any, sums: Any, particles: Any, constants: Any, control: Any):
        # after the viscosity's gamma_ij: the wall takes a solid pair's friction (and its noise) over
        if pair.solid:
            pair.wall_gamma = pair.gamma
            if wp.static(not slip):
                pair.wall_gamma = pair.gamma * pair.wall_ratio
            pair.gamma = 0.0
        return pair

    @wp.func(name=f"wall_pair_{tag}")
    def pair(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
        if pair.solid:
            if wp.static(slip):
                sums = wp.static(slip_pair)(sums, pair, constants)
            elif wp.static(central):
                rate = (pair.wall_gamma / (pair.r * pair.r)) * wp.outer(pair.r_ij, pair.r_ij)
                sums.wall_rate += rate
                sums.wall_flow += rate * pair.wall_reference
                if wp.static(thermal):
                    sums.wall_noise += (wp.sqrt(pair.wall_gamma) * pair.xi[0] / pair.r) * pair.r_ij
            else:
                sums.wall_rate += pair.wall_gamma
                sums.wall_flow += pair.wall_gamma * pair.wall_reference
                if wp.static(thermal):
                    xi = wp.cw_mul(wp.vec3(pair.xi[0], pair.xi[1], pair.xi[2]), constants.axes)
                    sums.wall_noise += (pair.sign * wp.sqrt(pair.wall_gamma)) * xi
        return sums

    @wp.func(name=f"wall_finish_{tag}")
    def finish(sums: Any, i: int, particles: Any, constants: Any, control: Any):
        # the friction -(R_i v_i - sum_j R_ij v_ref,ij) / m_i with R_i dt / m_i at most WALL_RATE_CAP, and its noise;
        # with slip, the normal and the tangential parts each with a cap of their own
        dt = control.dt[0]
        cap = rate_cap(sums.wall_rate, sums.inv_mi, dt)
        sums.acc -= (cap * sums.inv_mi) * (sums.wall_rate * sums.vi - sums.wall_flow)
        cap_t = cap
        if wp.static(slip):
            cap_t = rate_cap(sums.wall_rate_t, sums.inv_mi, dt)
            sums.acc -= (cap_t * sums.inv_mi) * (sums.wall_rate_t * sums.vi - sums.wall_flow_t)
        particles.wall_cap[i] = wp.vec2(cap, cap_t)
        if wp.static(thermal):
            noise = wp.sqrt(cap) * sums.wall_noise
            if wp.static(slip):
                noise += wp.sqrt(cap_t) * sums.wall_noise_t
            sums.acc += (wp.sqrt(2.0 * constants.walls.kT / dt) * sums.inv_mi) * noise
        return sums

    return Hooks(sums=sums, pair_fields=pair_fields, view=view, prepare=prepare, pair=pair, finish=finish)


@cache
def friction_reaction(slip: bool):
    """``reaction(after, before, j, s) -> vec3``: the wall friction [N] that fluid particle j's sums
    gained from one solid neighbour (``after`` less ``before``), times j's caps of the last force
    pass: minus the force of that solid particle on j's friction."""

    @wp.func(name=f"wall_reaction_{int(slip)}")
    def reaction(after: Any, before: Any, j: int, particles: Any):
        cap = particles.wall_cap[j]
        f = cap[0] * ((after.wall_flow - before.wall_flow) - (after.wall_rate - before.wall_rate) * after.vi)
        if wp.static(slip):
            f += cap[1] * ((after.wall_flow_t - before.wall_flow_t) - (after.wall_rate_t - before.wall_rate_t)
                           * after.vi)
        return f

    return reaction


@wp.func
def rate_cap(rate: Any, inv_m: float, dt: float) -> float:
    """The factor (at most 1) that keeps a fluid particle's wall friction rate R dt / m at most
    WALL_RATE_CAP: explicit friction is stable below 2."""
    x = rate_norm(rate) * inv_m * dt
    return wp.where(x > WALL_RATE_CAP, WALL_RATE_CAP / wp.max(x, WALL_RATE_CAP), 1.0)


@wp.func
def rate_norm(r: float) -> float:
    return r


@wp.func
def rate_norm(r: wp.mat33) -> float:  # noqa: F811 (an overload)
    """The largest absolute row sum of the friction tensor, a bound on its largest rate."""
    return wp.max(wp.max(wp.abs(r[0, 0]) + wp.abs(r[0, 1]) + wp.abs(r[0, 2]),
                         wp.abs(r[1, 0]) + wp.abs(r[1, 1]) + wp.abs(r[1, 2])),
                  wp.abs(r[2, 0]) + wp.abs(r[2, 1]) + wp.abs(r[2, 2]))


@cache
def wall_pressure_hooks(moving: bool):
    """The wall-pressure pass: P_w = sum_f (P_f + rho_f (g - a_w) . (x_w - x_f)) W_wf / sum_f W_wf."""

    @wp.func(name=f"wall_pressure_begin_{int(moving)}")
    def begin(i: int, particles: Any, constants: Any, control: Any):
        return wp.vec2(0.0)  # (sum of weighted pressures, sum of weights)

    @wp.func(name=f"wall_pressure_pair_{int(moving)}")
    def pair(sums: wp.vec2, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any, control: Any):
        if constants.phase_solid[particles.phase[j]] == 0:
            g = constants.walls.g
            if wp.static(moving):
                g = g - constants.walls.body_motion[ACCELERATION, particles.body[i]]
            w = kernel_value(r, constants.kernel)
            sums += wp.vec2(extrapolated_wall_pressure(neighbour_p(particles, j), particles.rho[j], g, r_ij) * w, w)
        return sums

    @wp.func(name=f"wall_pressure_finish_{int(moving)}")
    def finish(sums: wp.vec2, i: int, particles: Any, constants: Any, control: Any, out: Any):
        if sums[1] > 0.0:
            particles.p[i] = sums[0] / sums[1]

    return solid_particles, begin, pair, finish


@wp.func
def velocity_for_drift(i: int, particles: Any, constants: Any, control: Any):
    """A moving body's particles take its velocity at the middle of the step (before the drift)."""
    if constants.phase_solid[particles.phase[i]] != 0:
        particles.v[i] = constants.walls.body_motion[DRIFT, particles.body[i]]


@wp.func
def velocity_for_force(i: int, particles: Any, constants: Any, control: Any):
    """... and its velocity at the end of the step (before the force pass)."""
    if constants.phase_solid[particles.phase[i]] != 0:
        particles.v[i] = constants.walls.body_motion[END, particles.body[i]]


@register
@dataclass(frozen=True)
class Walls(Boundary):
    """Solids of particles (phases with ``solid``), no-slip or Navier walls; ``bodies``:
    warpsph.geometry.Body, indexed by the particles' ``body`` field. Its inputs: the body force g and
    the random stress's kT (the friction's noise); each phase's nu (Fluid.viscosities of the viscosity's
    nu: the ghost's curvature)."""

    name = "walls"
    requires = ("viscosity",)
    inputs = {"g": "body_force.g", "nu": "viscosity.nu", "kT": "random_stress.kT", "central": "viscosity.central"}
    FIELDS = (Field("wall_normal", wp.vec3, "", "a solid particle's unit outward normal (into the fluid)"),
              Field("wall_cap", wp.vec2, "", "the factors (at most 1) the rate caps put on a fluid particle's wall "
                    "friction in the last force pass, normal and tangential (Solver.body_forces)", primary=False),
              Field("wall_depth", float, "m", "a solid particle's distance below its body's surface"),
              BODY, SOLID_FORCE)
    Constants = WallConstants

    bodies: tuple = ()

    def key(self, model) -> tuple:
        return (self.translates_in_time(), thermal(model, self), self.slipping(), self.sliding(),
                bool(model.inputs(self)["central"]))

    def check(self, model):
        if self.slipping() and model.inputs(self)["central"]:
            raise ParameterError("viscous_form = 'central' with a Navier slip length (bodies "
                                 f"{[b.name for b in self.bodies if b.slip > 0]}): not allowed; the slip wall takes "
                                 "viscous_form = 'morris'")

    @property
    def fields(self) -> tuple:
        return self.FIELDS + (SLIP_FIELDS if self.slipping() else ())

    def slipping(self) -> bool:
        """Some body has a Navier slip length."""
        return any(b.slip > 0 for b in self.bodies)

    def moves_in_time(self) -> bool:
        """Some body's velocity, slide or spin is a function of time (``control`` runs before each step)."""
        return any(b.moves_in_time() for b in self.bodies)

    def translates_in_time(self) -> bool:
        """Some body's velocity is a function of time (its particles accelerate)."""
        return any(b.translates_in_time() for b in self.bodies)

    def sliding(self) -> bool:
        """Some body's surface moves along itself (Body.slide, Body.spin)."""
        return any(b.sliding() for b in self.bodies)

    def constants(self, model, device):
        k = WallConstants()
        inputs = model.inputs(self)
        k.dmin = WALL_DMIN * model.fluid.dx
        k.g = wp.vec3(*(inputs["g"] if inputs["g"] is not None else (0.0, 0.0, 0.0)))
        k.phase_nu = wp.array(model.fluid.viscosities(inputs["nu"]).astype(np.float32), dtype=float, device=device)
        k.kT = inputs["kT"] or 0.0
        k.body_motion = wp.zeros((3, max(len(self.bodies), 1)), dtype=wp.vec3, device=device)
        k.body_inv_slip = wp.array([inverse_slip(b.slip) for b in self.bodies] or [0.0], dtype=float, device=device)
        k.body_surface = wp.zeros((3, max(len(self.bodies), 1)), dtype=wp.vec3, device=device)
        if self.bodies:
            self.control(k, 0.0, 0.0)
        return k

    def control(self, k: WallConstants, t: float, dt: float):
        """The bodies' velocities for the step from t to t + dt [s] (mid-step, end) and their
        accelerations at its end (centred differences of the velocity over dt / 2); their surfaces'
        slide and spin at its end."""
        h = max(dt, 1e-300) / 2
        rows = np.zeros((3, len(self.bodies), 3), dtype=np.float32)
        surface = np.zeros((3, len(self.bodies), 3), dtype=np.float32)
        for b, body in enumerate(self.bodies):
            rows[DRIFT, b] = body.velocity_at(t + 0.5 * dt)
            rows[END, b] = body.velocity_at(t + dt)
            if body.translates_in_time() and dt > 0:
                rows[ACCELERATION, b] = (body.velocity_at(t + dt + 0.5 * h) - body.velocity_at(t + dt - 0.5 * h)) / h
            surface[:, b] = body.vector_at("slide", t + dt), body.spin_at(t + dt), body.centre
        k.body_motion.assign(rows)
        if self.bodies:
            k.body_surface.assign(surface)

    def dt_limits(self, model) -> dict:
        """None: the wall friction of a fluid particle, no-slip or Navier (whose tangential rate is
        at most the no-slip one), is capped at WALL_RATE_CAP / dt, stable at any step."""
        return {}

    def hooks(self, model) -> Hooks:
        return friction_hooks(*self.key(model))

    def reaction(self):
        """The wall friction's share of the force on a solid particle (warpsph.engine's solid_force)."""
        return friction_reaction(self.slipping())

    def stages(self, model) -> tuple:
        moving = self.translates_in_time()
        stages = (Stage(At.AFTER_DENSITY, "pressure", "neighbours", wall_pressure_hooks(moving), halo=("p",)),)
        if moving:
            stages += (Stage(At.START, "motion_for_drift", "particles", (velocity_for_drift,)),
                       Stage(At.AFTER_DENSITY, "motion_for_force", "particles", (velocity_for_force,), halo=("v",)))
        return stages


def thermal(model, walls) -> bool:
    """The walls' friction draws noise: the model has a kT (its random stress)."""
    return model.inputs(walls)["kT"] is not None
