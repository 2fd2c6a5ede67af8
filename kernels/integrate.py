"""Velocity Verlet (kick-drift-kick) and explicit Euler updates of one particle, and the fault
record that stops an unstable run (each a ``@wp.func`` of particle i; kernels.passes makes them
kernels)."""

from typing import Any

import warp as wp

from warpsph.kernels.geometry import farther_than, outside_box, wrap_periodic
from warpsph.kernels.passes import (position_and_density, store_position_and_density, store_velocity_and_pressure,
                                    velocity_and_pressure)

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation

FAULT_NAN = 1
FAULT_LEFT_DOMAIN = 2
FAULT_STALE_LIST = 3
FAULT_NAMES = {FAULT_NAN: "a position, velocity or acceleration is not finite",
               FAULT_LEFT_DOMAIN: "a particle left the domain along a non-periodic axis",
               FAULT_STALE_LIST: "a particle moved more than half the Verlet skin between list builds "
                                 "(the time-step limits were broken, or raise the skin)"}


@wp.func
def record_fault(fault: wp.array(dtype=wp.int32), step: int, index: int, particle: int, code: int):
    """Keep the first fault: (flag, step, particle id, criterion, index of the particle in the state)."""
    if wp.atomic_cas(fault, 0, 0, 1) == 0:
        fault[1] = step
        fault[2] = particle
        fault[3] = code
        fault[4] = index


@wp.func
def half_kick(i: int, particles: Any, constants: Any, control: Any, step: int):
    """Velocity Verlet half kick v += dt/2 a of a fluid particle in step ``step``, with compensated
    (Kahan) summation: ``v_carry`` keeps the rounding error of float32 v, which would otherwise
    bias slow viscous transients made of many small increments."""
    if constants.phase_solid[particles.phase[i]] == 0:
        vp = velocity_and_pressure(particles.near, i)  # v and P of i's record, read and written in one access each
        v = wp.vec3(vp[0], vp[1], vp[2])
        dv = 0.5 * control.dt[0] * particles.a[i] - particles.v_carry[i]
        vi = v + dv
        if not (wp.isfinite(vi[0]) and wp.isfinite(vi[1]) and wp.isfinite(vi[2])):
            record_fault(control.fault, step, i, particles.pid[i], FAULT_NAN)
        particles.v_carry[i] = (vi - v) - dv
        store_velocity_and_pressure(particles.near, i, wp.vec4(vi[0], vi[1], vi[2], vp[3]))


@wp.func
def kick(i: int, particles: Any, constants: Any, control: Any):
    """The first half kick of the step."""
    half_kick(i, particles, constants, control, control.step[0])


@wp.func
def closing_kick(i: int, particles: Any, constants: Any, control: Any):
    """The second half kick, which runs after the clock has moved on: its faults name the step before."""
    half_kick(i, particles, constants, control, control.step[0] - 1)


@wp.func
def move(i: int, particles: Any, constants: Any, control: Any, velocity: wp.vec3):
    """x_i += dt velocity with compensated (Kahan) summation, periodic wrap: ``x_carry`` keeps what
    float32 x drops, so that a particle whose dt |v| is below half an ulp of its coordinate still
    moves (slow creeping and capillary flows at the acoustic time step). The Verlet list stays valid
    while no particle has moved half the skin since it was built."""
    xn = position_and_density(particles.near, i)  # x and n of i's record, read and written in one access each
    x = wp.vec3(xn[0], xn[1], xn[2])
    dx = control.dt[0] * velocity - particles.x_carry[i]
    xi = x + dx
    particles.x_carry[i] = (xi - x) - dx
    if outside_box(xi, constants.box):
        record_fault(control.fault, control.step[0], i, particles.pid[i], FAULT_LEFT_DOMAIN)
    xi = wrap_periodic(xi, constants.box)
    if farther_than(xi, particles.x_built[i], constants.half_skin, constants.box):
        record_fault(control.fault, control.step[0], i, particles.pid[i], FAULT_STALE_LIST)
    store_position_and_density(particles.near, i, wp.vec4(xi[0], xi[1], xi[2], xn[3]))


@wp.func
def drift(i: int, particles: Any, constants: Any, control: Any):
    """Velocity Verlet drift x += dt v (solid particles move with their prescribed velocity)."""
    move(i, particles, constants, control, particles.v[i])


@wp.func
def euler(y: float, rate: float, dt: float) -> float:
    """Explicit Euler step y + dt dy/dt."""
    return y + dt * rate


@wp.func
def advance_clock(i: int, particles: Any, constants: Any, control: Any):
    """The step counter (the noise's counter) moves on by one (a launch of one thread)."""
    control.step[0] = control.step[0] + 1


@wp.func
def next_step(i: int, particles: Any, constants: Any, control: Any):
    """The end of a step (a launch of one thread per ensemble member g = i): the step counter moves
    on, and member g's flag of a particle past the list's trigger (``flag_moved``) is cleared."""
    if i == 0:
        advance_clock(i, particles, constants, control)
    control.moved[i] = 0
