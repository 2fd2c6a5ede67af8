"""Open boundaries along x: an inlet buffer that feeds the fluid at a prescribed velocity profile
and an outlet buffer held at a prescribed pressure (the buffer method of Tafuni, Domínguez, Vacondio
and Crespo 2018, zeroth-order extrapolation).

Every particle keeps a role (``open_role``):

- 0, the fluid;
- 1, the inlet buffer (x < x_in): it moves with the inflow u(y) and takes the Shepard mean of its
  fluid neighbours' pressure. When one crosses x_in it joins the fluid (at kB T > 0 with a
  thermal velocity added), and a free particle takes its place a buffer depth behind, with a new
  id (its own + the id stride: ids are never reused, so every pair's noise key is new);
- 2, the outlet buffer (x_out <= x < x_out + depth): it is held at p_out and moves along x with
  its lane's (particle row's) mean velocity of the lane's fluid neighbours (what leaves, leaves:
  the extrapolated velocity carries waves out instead of reflecting them off a wall; one velocity
  a lane keeps its particles apart). Past the buffer it is freed;
- 3, free: parked at a site of its own beyond the outlet, farther from every other particle than
  a list's radius, so that it has no neighbour and costs a particle's own work.

So the particle count of a run is fixed (the free particles are its reserve) while the count of
the fluid changes; output frames hold every particle with its role. The free particles form a
queue: each keeps its number in it (``open_queue``, its site the number modulo the sites), and
at every step the queue's head and tail and the index of each number are found again from
those numbers alone (a minimum, a maximum and a scatter: the same on every device, and a restart
needs nothing but the particles). A particle placed at the inlet asks for the next list build by
its displacement since the last (the list's trigger, as a particle that moved); a place the
queue cannot fill waits (it moves on with the buffer). One device, one run: the term refuses
batched ensembles (their members would share the free particles) and several MPI ranks.
"""

from dataclasses import dataclass
import sys
from typing import Any

import numpy as np
import warp as wp

from warpsph.kernels.integrate import move
from warpsph.kernels.open_boundaries import inflow_speed, parking_site, thermal_velocity
from warpsph.kernels.passes import neighbour_p, neighbour_v, position_and_density, store_position_and_density
from warpsph.kernels.smoothing import kernel_value
from warpsph.params import ParameterError
from warpsph.terms.base import At, Field, Stage, Term, register

FLUID, INLET, OUTLET, FREE = 0, 1, 2, 3  # the roles
# the counters: the queue's first and next numbers, those taken and freed in this step, and 1 from the
# step's drift to the end of its after-density stages (0 when a restart re-derives P outside a step)
HEAD, TAIL, TAKEN, ARRIVED, STEPPED = 0, 1, 2, 3, 4
EMPTY = 2 ** 31 - 1  # the head of an empty queue
vec5 = wp.types.vector(length=5, dtype=float)


@wp.struct
class OpenConstants:
    x_in: float  # the inlet plane [m]
    depth_in: float  # the inlet buffer's depth [m]
    width: float  # the channel's width [m], 0 < y < width
    u_mean: float  # the inflow's mean speed [m/s]
    parabolic: int  # 1: the Poiseuille profile; 0: uniform
    pressure_inlet: int  # 1: the inlet held at p_in, each lane moving with its fluid neighbours' mean v_x
    p_in: float  # the inlet's pressure [Pa] (pressure_inlet)
    lanes: int  # the buffers' lanes across the width (their particle rows)
    lane_sums: wp.array(dtype=wp.vec2)  # per lane, the inlet's then the outlet's: sum_f W v_x, sum_f W
    x_out: float  # the outlet plane [m]
    depth_out: float  # the outlet buffer's depth [m]
    p_out: float  # the outlet's pressure [Pa]
    impedance: float  # rho0 c [kg/(m^2 s) in 3D]: the outlet's characteristic condition
    site_origin: wp.vec3  # the parking lattice's first site [m]
    site_spacing: float  # [m]
    site_rows: int
    sites: int
    id_stride: int  # a place filled at the inlet takes the id of the particle it follows + this
    thermal_speed: float  # sqrt(kB T / m) [m/s] of an entering particle (0 at kB T = 0)
    free: wp.array(dtype=wp.int32)  # the index of the free particle of each queue number (modulo sites)
    counts: wp.array(dtype=wp.int32)  # HEAD, TAIL, TAKEN, ARRIVED, STEPPED


@wp.func
def inflow(i: int, particles: Any, constants: Any) -> wp.vec3:
    """The inlet buffer's velocity: the profile's, or at a held pressure its lane's."""
    k = constants.open_boundaries
    if k.pressure_inlet != 0:
        return particles.open_velocity[i]
    return wp.vec3(inflow_speed(particles.x[i][1], k.width, k.u_mean, k.parabolic), 0.0, 0.0)


@wp.func
def lane(i: int, particles: Any, constants: Any) -> int:
    k = constants.open_boundaries
    return wp.clamp(int(wp.floor(particles.x[i][1] / k.width * float(k.lanes))), 0, k.lanes - 1)


@wp.func
def set_position(i: int, particles: Any, x: wp.vec3):
    """Place particle i at x, its number density kept. Its position at the last build stays: its list
    and its place in the others' are those of that position until the next build (which its
    displacement asks for), the same lists as a restart builds from the build's positions."""
    xn = position_and_density(particles.near, i)
    store_position_and_density(particles.near, i, wp.vec4(x[0], x[1], x[2], xn[3]))
    particles.x_carry[i] = wp.vec3(0.0)
    particles.v_carry[i] = wp.vec3(0.0)


@wp.func
def glide(i: int, particles: Any, control: Any, u: wp.vec3):
    """x_i += dt u, compensated as the drift's, of an inlet buffer particle: prescribed, it may move
    on a list of the place it was taken from until the next build (no check of its list)."""
    xn = position_and_density(particles.near, i)
    x = wp.vec3(xn[0], xn[1], xn[2])
    dx = control.dt[0] * u - particles.x_carry[i]
    xi = x + dx
    particles.x_carry[i] = (xi - x) - dx
    store_position_and_density(particles.near, i, wp.vec4(xi[0], xi[1], xi[2], xn[3]))


@wp.func
def open_drift(i: int, particles: Any, constants: Any, control: Any):
    """The drift: the fluid and the solids as velocity Verlet's, the inlet buffer with the inflow,
    the outlet buffer with its extrapolated velocity; then the roles that the planes change."""
    k = constants.open_boundaries
    if i == 0:
        k.counts[STEPPED] = 1
    role = particles.open_role[i]
    if role == FREE:
        return
    if constants.phase_solid[particles.phase[i]] != 0:
        move(i, particles, constants, control, particles.v[i])
        return
    if role == INLET:
        u = inflow(i, particles, constants)
        particles.v[i] = u
        glide(i, particles, control, u)
        if particles.x[i][0] >= k.x_in:
            particles.open_role[i] = FLUID
            particles.open_spawn[i] = 1
            if k.thermal_speed > 0.0:
                particles.v[i] = u + thermal_velocity(particles.pid[i], control.step[0], k.thermal_speed,
                                                      constants.axes, constants.round_keys)
        return
    if role == OUTLET:  # not integrated: it moves with its fluid neighbours' velocity
        particles.v[i] = particles.open_velocity[i]
    move(i, particles, constants, control, particles.v[i])
    if role == FLUID and particles.x[i][0] >= k.x_out:
        particles.open_role[i] = OUTLET
        particles.open_velocity[i] = particles.v[i]


@wp.func
def reset_queue(i: int, particles: Any, constants: Any, control: Any):
    if i == 0:
        k = constants.open_boundaries
        k.counts[HEAD] = EMPTY
        k.counts[TAIL] = 0
        k.counts[TAKEN] = 0
        k.counts[ARRIVED] = 0
        for n in range(2 * k.lanes):
            k.lane_sums[n] = wp.vec2(0.0)


@wp.func
def end_of_step(i: int, particles: Any, constants: Any, control: Any):
    if i == 0:
        constants.open_boundaries.counts[STEPPED] = 0


@wp.func
def find_queue(i: int, particles: Any, constants: Any, control: Any):
    """The queue's head and tail from its numbers, and the index of each number."""
    if particles.open_role[i] == FREE:
        k = constants.open_boundaries
        q = particles.open_queue[i]
        wp.atomic_min(k.counts, HEAD, q)
        wp.atomic_max(k.counts, TAIL, q + 1)
        k.free[q % k.sites] = i


@wp.func
def free_and_fill(i: int, particles: Any, constants: Any, control: Any):
    """An outlet particle past the buffer joins the queue's tail, parked at its site; a particle
    that joined the fluid at the inlet has the place a buffer depth behind it filled by the queue's
    head (the inflow's velocity, a new id); its displacement from the last build asks for the next."""
    k = constants.open_boundaries
    if k.counts[STEPPED] == 0:
        return  # not in a step (a restart re-deriving P): the state stays as it is
    if particles.open_role[i] == OUTLET and particles.x[i][0] >= k.x_out + k.depth_out:
        q = k.counts[TAIL] + wp.atomic_add(k.counts, ARRIVED, 1)  # an empty queue's tail is 0
        x = parking_site(q % k.sites, k.site_origin, k.site_spacing, k.site_rows)
        set_position(i, particles, x)  # parked: beyond every list's reach
        particles.v[i] = wp.vec3(0.0)
        particles.open_role[i] = FREE
        particles.open_queue[i] = q
        return
    if particles.open_spawn[i] == 0:
        return
    if k.counts[HEAD] == EMPTY:
        return  # the queue has none: it waits (the place moves on with the buffer)
    q = k.counts[HEAD] + wp.atomic_add(k.counts, TAKEN, 1)
    if q >= k.counts[TAIL]:
        return
    s = k.free[q % k.sites]
    particles.open_spawn[i] = 0
    x = particles.x[i] - wp.vec3(k.depth_in, 0.0, 0.0)
    set_position(s, particles, x)
    particles.pid[s] = particles.pid[i] + k.id_stride
    particles.open_role[s] = INLET
    particles.open_velocity[s] = particles.open_velocity[i]  # its lane's (a held inlet pressure)
    particles.v[s] = inflow(s, particles, constants)
    particles.a[s] = wp.vec3(0.0)


@wp.func
def buffer_select(i: int, particles: Any, constants: Any) -> bool:
    role = particles.open_role[i]
    return (role == INLET or role == OUTLET) and constants.phase_solid[particles.phase[i]] == 0


@wp.func
def buffer_begin(i: int, particles: Any, constants: Any, control: Any):
    return vec5(0.0)  # sum_f W (1, p_f, v_f): Shepard's weight and numerators


@wp.func
def buffer_pair(sums: vec5, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any, control: Any):
    if particles.open_role[j] == FLUID and constants.phase_solid[particles.phase[j]] == 0:
        w = kernel_value(r, constants.kernel)
        v = neighbour_v(particles, j)
        sums += w * vec5(1.0, neighbour_p(particles, j), v[0], v[1], v[2])
    return sums


@wp.func
def buffer_finish(sums: vec5, i: int, particles: Any, constants: Any, control: Any, out: Any):
    """The inlet buffer: P the Shepard mean of its fluid neighbours' (at a held pressure P = p_in, and
    its neighbours' W v_x and W summed for its lane); the outlet buffer: their W v_x and W summed
    for its lane, P = p_out + rho0 c (v_x - u_developed(y)) (at a held inlet pressure p_out)."""
    k = constants.open_boundaries
    if particles.open_role[i] == OUTLET:
        v = particles.open_velocity[i]
        if k.counts[STEPPED] != 0:  # in a step (not a restart re-deriving P): the lane's sums
            wp.atomic_add(k.lane_sums, k.lanes + lane(i, particles, constants), wp.vec2(sums[2], sums[0]))
        # p_out plus rho0 c times the outgoing velocity's excess over the developed flow's: a sound
        # wave leaving (p' = rho0 c u') passes the outlet instead of reflecting off a held pressure
        particles.p[i] = k.p_out + k.impedance * (v[0] - inflow_speed(particles.x[i][1], k.width, k.u_mean, 1))
    elif k.pressure_inlet != 0:
        particles.p[i] = k.p_in
        if k.counts[STEPPED] != 0:
            wp.atomic_add(k.lane_sums, lane(i, particles, constants), wp.vec2(sums[2], sums[0]))
    elif sums[0] > 0.0:
        particles.p[i] = sums[1] / sums[0]


@wp.func
def lane_velocity(i: int, particles: Any, constants: Any, control: Any):
    """Each outlet particle (and at a held pressure each inlet particle) moves with its lane's mean
    v_x of the lane's fluid neighbours, the last it had where none: a lane keeps its spacing, and
    a place filled at an inlet lane's back is free."""
    k = constants.open_boundaries
    role = particles.open_role[i]
    if k.counts[STEPPED] == 0 or not (role == OUTLET or (role == INLET and k.pressure_inlet != 0)):
        return
    sums = k.lane_sums[lane(i, particles, constants) + wp.where(role == OUTLET, k.lanes, 0)]
    if sums[1] > 0.0:  # along x: the lanes stay clear of the walls
        particles.open_velocity[i] = wp.vec3(sums[0] / sums[1], 0.0, 0.0)
    particles.v[i] = particles.open_velocity[i]


OPEN_ROLE = Field("open_role", wp.int32, "", "0 fluid, 1 inlet buffer, 2 outlet buffer, 3 free", output="open_role")


@register
@dataclass(frozen=True)
class OpenBoundaries(Term):
    """An inlet (x < ``x_in``, ``depth_in`` deep) at the inflow of mean ``u_mean`` across a channel
    0 < y < ``width`` and an outlet (``x_out`` to ``x_out + depth_out``) at ``p_out``; the free
    particles park on ``sites`` sites from ``site_origin``, ``site_spacing`` apart in ``site_rows``
    rows (a free particle at the start: its queue number its site's). ``id_stride``: the particle
    count, with the inlet buffer's ids the highest at the start."""

    name = "open_boundaries"
    fields = (OPEN_ROLE, Field("open_spawn", wp.int32, "", "1: a place behind it at the inlet is to be filled"),
              Field("open_queue", wp.int32, "", "a free particle's number in the queue"),
              Field("open_velocity", wp.vec3, "m s-1", "an outlet buffer particle's velocity (its fluid neighbours' "
                    "Shepard mean, the last it had them)"))
    conflicts = {"transport_velocity": "the open boundaries replace the drift, as the transport velocity does",
                 "shifting": "the open boundaries replace the drift, as particle shifting does"}
    inputs = {"kT": "random_stress.kT"}
    Constants = OpenConstants

    x_in: float = 0.0
    depth_in: float = 0.0
    width: float = 0.0
    u_mean: float = 0.0
    parabolic: bool = True
    x_out: float = 0.0
    depth_out: float = 0.0
    p_out: float = 0.0
    p_in: float | None = None  # a pressure [Pa] that holds the inlet, instead of the inflow's profile
    lanes: int = 1  # the buffers' particle rows across the width
    site_origin: tuple = (0.0, 0.0, 0.0)
    site_spacing: float = 0.0
    site_rows: int = 1
    sites: int = 1
    id_stride: int = 1

    def check(self, model):
        mpi = sys.modules.get("mpi4py.MPI")  # an MPI run has it imported (warpsph.parallel.launch)
        if mpi is not None and mpi.COMM_WORLD.Get_size() > 1:
            raise ParameterError("term 'open_boundaries' runs on one rank (the free particles are a rank's own); "
                                 "allowed: --ranks 1")
        if model.batched:
            raise ParameterError("term 'open_boundaries' cannot run in a batched ensemble (its members would share "
                                 "the free particles); allowed: one run (no --ensemble)")
        support = model.fluid.support
        for name in ("depth_in", "depth_out"):
            if getattr(self, name) < support:
                raise ParameterError(f"parameter '{name}' = {getattr(self, name):g} m is not allowed: a buffer must "
                                     f"be at least the kernel's support deep, {support:g} m")
        if not self.x_out > self.x_in:
            raise ParameterError(f"parameter 'x_out' = {self.x_out:g} m is not allowed: must be > x_in = {self.x_in:g} m")
        if self.site_spacing <= 1.1 * support:
            raise ParameterError(f"parameter 'site_spacing' = {self.site_spacing:g} m is not allowed: parked particles "
                                 f"must be farther apart than a list's radius; allowed: > {1.1 * support:g} m")

    def dt_limits(self, model) -> dict:
        # a place filled at the inlet is a buffer depth behind: the buffer may move at most half a
        # spacing a step, or the places would be filled out of order
        peak = (1.5 if self.parabolic else 1.0) * abs(self.u_mean)
        return {"inflow (half a spacing a step)": 0.5 * model.fluid.dx / peak} if peak > 0 else {}

    def constants(self, model, device):
        k = OpenConstants()
        for name in ("x_in", "depth_in", "width", "u_mean", "x_out", "depth_out", "p_out", "site_spacing"):
            setattr(k, name, float(getattr(self, name)))
        k.parabolic = int(self.parabolic)
        k.pressure_inlet, k.p_in, k.lanes = int(self.p_in is not None), float(self.p_in or 0.0), int(self.lanes)
        k.lane_sums = wp.zeros(2 * max(self.lanes, 1), dtype=wp.vec2, device=device)  # the inlet's, the outlet's
        # the characteristic condition takes the developed flow of the inflow's mean; with a held inlet
        # pressure the flow is the run's to find, and the outlet holds p_out alone
        k.impedance = float(model.fluid.rho0 * model.fluid.sound_speed) if self.p_in is None else 0.0
        k.site_origin = wp.vec3(*self.site_origin)
        k.site_rows, k.sites, k.id_stride = int(self.site_rows), int(self.sites), int(self.id_stride)
        kT = model.inputs(self)["kT"] or 0.0
        mass = model.fluid.rho0 * model.fluid.dx ** model.fluid.dim
        k.thermal_speed = float(np.sqrt(kT / mass))
        k.free = wp.zeros(self.sites, dtype=wp.int32, device=device)
        k.counts = wp.zeros(5, dtype=wp.int32, device=device)
        return k

    def stages(self, model) -> tuple:
        return (Stage(At.DRIFT, "drift", "particles", (open_drift,)),
                Stage(At.AFTER_DENSITY, "reset_queue", "particles", (reset_queue,)),
                Stage(At.AFTER_DENSITY, "find_queue", "particles", (find_queue,)),
                Stage(At.AFTER_DENSITY, "free_and_fill", "particles", (free_and_fill,)),
                Stage(At.AFTER_DENSITY, "buffers", "neighbours", (buffer_select, buffer_begin, buffer_pair,
                                                                  buffer_finish), halo=("p", "v")),
                Stage(At.AFTER_DENSITY, "lane_velocity", "particles", (lane_velocity,)),
                Stage(At.AFTER_DENSITY, "end_of_step", "particles", (end_of_step,)))
