"""Weakly compressible SPH in number-density form (the seed's "SPH discretization" slide).

Operators, one function each, then a kernel factory that compiles in only the terms a scenario
switches on (``wp.static``): a term that is off costs nothing at run time.

Notation: n_i = sum_j W_ij is the number density [1/m^d], rho_i = m_i n_i, r_ij = x_i - x_j
(minimum image), grad W_ij = W'(r_ij) r_ij / r_ij taken at x_i, mu the dynamic viscosity.
"""

import warp as wp

from warpsph.kernels.geometry import Box, minimum_image, outside_box, wrap_periodic

EOS_LINEAR = 0
EOS_TAIT = 1

FAULT_NAN = 1
FAULT_LEFT_DOMAIN = 2
FAULT_NAMES = {FAULT_NAN: "a position, velocity or acceleration is not finite",
               FAULT_LEFT_DOMAIN: "a particle left the domain along a non-periodic axis"}


@wp.struct
class FluidModel:
    """Constants of a weakly compressible fluid (SI units)."""

    support: float  # kernel support radius r_c [m]
    w_norm: float  # sigma_d / h^d [1/m^d]
    rho0: float  # reference density [kg/m^3]
    c2: float  # sound speed squared [m^2/s^2]
    tait_gamma: float  # Tait exponent (EOS_TAIT only)
    mu: float  # dynamic viscosity [Pa s]
    nu: float  # kinematic viscosity [m^2/s]
    eta2: float  # viscous regulariser eta^2 = 0.01 h^2 [m^2]
    g: wp.vec3  # body force per unit mass [m/s^2]
    wall_dmin: float  # smallest fluid-wall distance used in the wall extrapolation [m]


@wp.func
def record_fault(fault: wp.array(dtype=wp.int32), step: int, particle: int, code: int):
    """Keep the first fault: (flag, step, particle id, criterion)."""
    if wp.atomic_cas(fault, 0, 0, 1) == 0:
        fault[1] = step
        fault[2] = particle
        fault[3] = code


# --- operators -------------------------------------------------------------------------------

@wp.func
def pressure_from_density(rho: float, m: FluidModel, eos: int) -> float:
    """Weakly compressible equation of state: linear c^2 (rho - rho0) or Tait B((rho/rho0)^gamma - 1)."""
    if eos == EOS_TAIT:
        return m.rho0 * m.c2 / m.tait_gamma * (wp.pow(rho / m.rho0, m.tait_gamma) - 1.0)
    return m.c2 * (rho - m.rho0)


@wp.func
def pressure_acceleration(p_i: float, n_i: float, p_j: float, n_j: float, m_i: float,
                          grad_w: wp.vec3) -> wp.vec3:
    """Seed, SPH discretization: dv_i/dt = -sum_j (P_j/n_j^2 + P_i/n_i^2) grad W_ij / m_i."""
    return -(p_j / (n_j * n_j) + p_i / (n_i * n_i)) / m_i * grad_w


@wp.func
def viscous_acceleration(mu: float, n_i: float, n_j: float, m_i: float, v_ij: wp.vec3, r_ij: wp.vec3,
                         grad_w: wp.vec3, eta2: float) -> wp.vec3:
    """Seed, nonlocal momentum eq., viscous term (Morris 1997 form):
    (2 mu / (m_i n_i n_j)) (r_ij . grad W_ij) / (r_ij^2 + eta^2) (v_i - v_j)."""
    return (2.0 * mu / (m_i * n_i * n_j)) * wp.dot(r_ij, grad_w) / (wp.dot(r_ij, r_ij) + eta2) * v_ij


@wp.func
def wall_ghost_velocity_difference(v_i: wp.vec3, v_wall: wp.vec3, d_i: float, d_j: float,
                                   normal: wp.vec3, m: FluidModel) -> wp.vec3:
    """v_i - v_j for wall particle j, extrapolated through the wall along its normal (Morris 1997),
    exact for a quadratic profile: u(y) = a y + c y^2 with u(0) = 0 (no slip) and the curvature c
    fixed by the momentum balance at a wall at rest, nu u'' = -g_t."""
    g_t = m.g - wp.dot(m.g, normal) * normal
    return (1.0 + d_j / d_i) * (v_i - v_wall) + (d_j * (d_i + d_j) / (2.0 * m.nu)) * g_t


# --- kernels -----------------------------------------------------------------------------------

@wp.kernel
def kick(v: wp.array(dtype=wp.vec3), v_carry: wp.array(dtype=wp.vec3), a: wp.array(dtype=wp.vec3),
         phase: wp.array(dtype=wp.int32), phase_solid: wp.array(dtype=wp.int32), half_dt: float,
         pid: wp.array(dtype=wp.int32), step: int, fault: wp.array(dtype=wp.int32)):
    """Velocity Verlet half kick v += dt/2 a of the fluid particles, with compensated (Kahan)
    summation: ``v_carry`` keeps the rounding error of float32 v, which would otherwise bias
    slow viscous transients made of many small increments."""
    i = wp.tid()
    if phase_solid[phase[i]] != 0:
        return
    dv = half_dt * a[i] - v_carry[i]
    vi = v[i] + dv
    if not (wp.isfinite(vi[0]) and wp.isfinite(vi[1]) and wp.isfinite(vi[2])):
        record_fault(fault, step, pid[i], FAULT_NAN)
    v_carry[i] = (vi - v[i]) - dv
    v[i] = vi


@wp.kernel
def drift(x: wp.array(dtype=wp.vec3), v: wp.array(dtype=wp.vec3), dt: float, box: Box,
          pid: wp.array(dtype=wp.int32), step: int, fault: wp.array(dtype=wp.int32)):
    """Velocity Verlet drift x += dt v (walls move with their prescribed velocity), periodic wrap."""
    i = wp.tid()
    xi = x[i] + dt * v[i]
    if outside_box(xi, box):
        record_fault(fault, step, pid[i], FAULT_LEFT_DOMAIN)
    x[i] = wrap_periodic(xi, box)


def make_fluid_kernels(*, shape, shape_dq, eos: int, viscous: bool, body_force: bool, walls: bool):
    """Density and force kernels with only the switched-on terms compiled in.

    ``shape``/``shape_dq`` are the smoothing kernel's Warp functions (kernels.smoothing).
    Returns (number_density_kernel, acceleration_kernel).
    """

    @wp.func
    def kernel_value(r: float, m: FluidModel) -> float:
        return m.w_norm * wp.static(shape)(r / m.support)

    @wp.func
    def kernel_gradient(r_ij: wp.vec3, r: float, m: FluidModel) -> wp.vec3:
        return (m.w_norm / (m.support * r) * wp.static(shape_dq)(r / m.support)) * r_ij

    @wp.kernel(module="unique")
    def number_density(grid: wp.uint64, q: wp.array(dtype=wp.vec3), query_radius: float,
                       x: wp.array(dtype=wp.vec3), mass: wp.array(dtype=float), phase: wp.array(dtype=wp.int32),
                       phase_solid: wp.array(dtype=wp.int32), box: Box, m: FluidModel,
                       n: wp.array(dtype=float), rho: wp.array(dtype=float), p: wp.array(dtype=float)):
        # seed, SPH discretization: n_i = sum_j W(r_i - r_j), rho_i = m_i n_i, P_i = P(rho_i)
        i = wp.tid()
        if phase_solid[phase[i]] != 0:
            return
        xi = x[i]
        s = float(0.0)
        for j in wp.hash_grid_query(grid, q[i], query_radius):
            r = wp.length(minimum_image(xi - x[j], box))
            if r < m.support:
                s += kernel_value(r, m)
        n[i] = s
        rho[i] = mass[i] * s
        p[i] = pressure_from_density(rho[i], m, wp.static(eos))

    @wp.kernel(module="unique")
    def acceleration(grid: wp.uint64, q: wp.array(dtype=wp.vec3), query_radius: float,
                     x: wp.array(dtype=wp.vec3), v: wp.array(dtype=wp.vec3), mass: wp.array(dtype=float),
                     n: wp.array(dtype=float), rho: wp.array(dtype=float), p: wp.array(dtype=float),
                     phase: wp.array(dtype=wp.int32), phase_solid: wp.array(dtype=wp.int32),
                     wall_normal: wp.array(dtype=wp.vec3), wall_depth: wp.array(dtype=float),
                     box: Box, m: FluidModel, a: wp.array(dtype=wp.vec3)):
        i = wp.tid()
        if phase_solid[phase[i]] != 0:
            return
        xi = x[i]
        vi = v[i]
        ni = n[i]
        pi = p[i]
        mi = mass[i]
        acc = wp.vec3(0.0)
        if wp.static(body_force):
            acc = m.g
        for j in wp.hash_grid_query(grid, q[i], query_radius):
            if j == i:
                continue
            r_ij = minimum_image(xi - x[j], box)
            r = wp.length(r_ij)
            if r >= m.support:
                continue
            grad_w = kernel_gradient(r_ij, r, m)
            pj = float(0.0)
            nj = float(0.0)
            v_ij = wp.vec3(0.0)
            solid = False
            if wp.static(walls):
                solid = phase_solid[phase[j]] != 0
            if solid:
                # wall particle j seen from fluid particle i: mirror state across the wall plane
                normal = wall_normal[j]
                d_j = wall_depth[j]
                d_i = wp.max(wp.dot(r_ij, normal) - d_j, m.wall_dmin)
                nj = ni
                pj = pi - rho[i] * wp.dot(m.g, normal) * (d_i + d_j)
                v_ij = wall_ghost_velocity_difference(vi, v[j], d_i, d_j, normal, m)
            else:
                nj = n[j]
                pj = p[j]
                v_ij = vi - v[j]
            acc += pressure_acceleration(pi, ni, pj, nj, mi, grad_w)
            if wp.static(viscous):
                acc += viscous_acceleration(m.mu, ni, nj, mi, v_ij, r_ij, grad_w, m.eta2)
        a[i] = acc

    @wp.kernel(module="unique")
    def viscous_moment(grid: wp.uint64, q: wp.array(dtype=wp.vec3), query_radius: float,
                       x: wp.array(dtype=wp.vec3), n: wp.array(dtype=float), phase: wp.array(dtype=wp.int32),
                       phase_solid: wp.array(dtype=wp.int32), box: Box, m: FluidModel, dim: float,
                       moment: wp.array(dtype=float)):
        # -(1/d) sum_j (r_ij . grad W_ij) r_ij^2 / ((r_ij^2 + eta^2) n_j): 1 for exact quadrature,
        # so that the viscous operator's Laplacian is exact on quadratic fields
        i = wp.tid()
        if phase_solid[phase[i]] != 0:
            return
        xi = x[i]
        s = float(0.0)
        for j in wp.hash_grid_query(grid, q[i], query_radius):
            r_ij = minimum_image(xi - x[j], box)
            r = wp.length(r_ij)
            if j == i or r >= m.support:
                continue
            r2 = r * r
            nj = n[i]
            if phase_solid[phase[j]] == 0:
                nj = n[j]
            s -= wp.dot(r_ij, kernel_gradient(r_ij, r, m)) * r2 / ((r2 + m.eta2) * nj)
        moment[i] = s / dim

    return number_density, acceleration, viscous_moment
