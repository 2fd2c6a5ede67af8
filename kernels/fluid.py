"""Weakly compressible SPH in number-density form (the seed's "SPH discretization" slide).

Operators, one function each, then a kernel factory that compiles in only the terms a scenario
switches on (``wp.static``): a term that is off costs nothing at run time.

Notation: n_i = sum_j W_ij is the number density [1/m^d], rho_i = m_i n_i, r_ij = x_i - x_j
(minimum image), grad W_ij = W'(r_ij) r_ij / r_ij taken at x_i, mu the dynamic viscosity.

Fluctuations (Landau-Lifshitz, seed slide 3) enter through fluctuation-dissipation of the
discrete operators themselves. The viscous term is a pair friction F_ij = -gamma_ij (v_i - v_j)
with gamma_ij = -2 mu (r_ij . grad W_ij) / ((r_ij^2 + eta^2) n_i n_j) >= 0, so the random pair
force is sqrt(2 kB T gamma_ij / dt) xi_ij (xi_ij three zero-mean unit-variance numbers, xi_ji = -xi_ij): the
Gibbs state at kB T is stationary and the continuum limit has the random stress of covariance
2 mu kB T. Likewise the diffusion term is a pair conductance kappa_ij (m_i dC_i/dt =
-sum_j kappa_ij (C_i - C_j)) and the random flux is sqrt(2 m0 C(1 - C) kappa_ij / dt) xi_ij,
whose continuum covariance is 2 m0 D C(1 - C) rho. Both are antisymmetric per pair, so total
momentum and sum_i m_i C_i are conserved exactly by the noise. Random numbers: Philox keyed by
the run seed and counted by (min id, max id, step, stream) (kernels.philox).
"""

from dataclasses import dataclass

import warp as wp

from warpsph.kernels.geometry import Box, minimum_image, outside_box, wrap_periodic
from warpsph.kernels.multiphase import SHAPES, pairwise_force
from warpsph.kernels.philox import pair_noise, vec2u

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation

EOS_LINEAR = 0
EOS_TAIT = 1

FAULT_NAN = 1
FAULT_LEFT_DOMAIN = 2
FAULT_STALE_LIST = 3
FAULT_NAMES = {FAULT_NAN: "a position, velocity or acceleration is not finite",
               FAULT_LEFT_DOMAIN: "a particle left the domain along a non-periodic axis",
               FAULT_STALE_LIST: "a particle moved more than half the Verlet skin between list builds "
                                 "(the time-step limits were broken, or raise the skin)"}


@wp.struct
class FluidModel:
    """Constants of a weakly compressible fluid (SI units)."""

    support: float  # kernel support radius r_c [m]
    inv_support: float  # 1 / r_c [1/m]
    w_norm: float  # sigma_d / h^d [1/m^d]
    grad_norm: float  # w_norm / r_c [1/m^(d+1)]
    rho0: float  # reference density [kg/m^3]
    c2: float  # sound speed squared [m^2/s^2]
    tait_gamma: float  # Tait exponent (EOS_TAIT only)
    mu: float  # dynamic viscosity [Pa s]
    nu: float  # kinematic viscosity [m^2/s]
    eta2: float  # viscous regulariser eta^2 = (0.01 h)^2 [m^2]
    g: wp.vec3  # body force per unit mass [m/s^2]
    wall_dmin: float  # smallest fluid-wall distance used in the wall extrapolation [m]
    kT: float  # thermal energy kB T [J]
    diffusivity: float  # solute diffusion coefficient D [m^2/s]
    solute_mass: float  # molecular mass m0 of the solute [kg] (random diffusion flux)
    key: vec2u  # Philox key of the run seed
    axes: wp.vec3  # 1 on the dim active axes, 0 on the others (2D: z)
    h_int: float  # pairwise-force cut-off [m]
    inv_h_int: float  # 1 / h_int [1/m] (0 without pairwise forces)
    p_background: float  # background pressure added by the equation of state [Pa]


@dataclass(frozen=True)
class Terms:
    """Which terms a scenario switches on; each one off is compiled out."""

    eos: int = EOS_LINEAR
    viscous: bool = True
    body_force: bool = False
    walls: bool = False
    thermal_noise: bool = False  # random stress (kB T > 0)
    diffusion: bool = False  # advection-diffusion of a concentration C (D > 0)
    diffusion_noise: bool = False  # random diffusion flux (m0 > 0)
    pairwise: str = ""  # pairwise-force shape ("cosine", "gaussian"); "" for none
    phase_viscosity: bool = False  # phases of different viscosity (density ratio != 1)
    continuity: bool = False  # n from the continuity equation in the force pass (no density pass)


@wp.func
def record_fault(fault: wp.array(dtype=wp.int32), step: int, particle: int, code: int):
    """Keep the first fault: (flag, step, particle id, criterion)."""
    if wp.atomic_cas(fault, 0, 0, 1) == 0:
        fault[1] = step
        fault[2] = particle
        fault[3] = code


# --- operators -------------------------------------------------------------------------------

@wp.func
def pressure_from_density(rho_ratio: float, m: FluidModel, eos: int) -> float:
    """Weakly compressible equation of state of a phase at rho / rho0_k = rho_ratio, with the bulk
    modulus K = rho0 c^2 of every phase: linear K (rho_ratio - 1) or Tait (K / gamma)(rho_ratio^gamma - 1),
    plus the background pressure."""
    if eos == EOS_TAIT:
        return m.rho0 * m.c2 / m.tait_gamma * (wp.pow(rho_ratio, m.tait_gamma) - 1.0) + m.p_background
    return m.rho0 * m.c2 * (rho_ratio - 1.0) + m.p_background


@wp.func
def pressure_per_n2m(p: float, inv_n: float, inv_m: float) -> float:
    """P / (n^2 m_i) [m^(d+2)/s^2] from the reciprocals 1/n and 1/m_i, multiplied as P / (n m) / n:
    P / n^2 alone falls below float32's normal range at micrometre spacings (n ~ 1e18 /m^3), where
    every operation on it takes a slow path."""
    return p * (inv_n * inv_m) * inv_n


@wp.func
def pressure_acceleration(coef_i: float, coef_j: float, grad_w: wp.vec3) -> wp.vec3:
    """Seed, SPH discretization: dv_i/dt = -sum_j (P_j/n_j^2 + P_i/n_i^2) grad W_ij / m_i, with
    coef = pressure_per_n2m(P, 1/n, 1/m_i) of each particle."""
    return -(coef_j + coef_i) * grad_w


@wp.func
def pair_friction(mu: float, inv_n_i: float, inv_n_j: float, r_ij: wp.vec3, grad_w: wp.vec3, eta2: float) -> float:
    """Seed, nonlocal momentum eq., viscous term (Morris 1997 form) as a pair friction [kg/s]:
    gamma_ij = -2 mu (r_ij . grad W_ij) / ((r_ij^2 + eta^2) n_i n_j); F_ij = -gamma_ij (v_i - v_j)."""
    return -2.0 * mu * wp.dot(r_ij, grad_w) * inv_n_i * inv_n_j / (wp.dot(r_ij, r_ij) + eta2)


@wp.func
def pair_viscosity(mu_i: float, mu_j: float) -> float:
    """Harmonic mean 2 mu_i mu_j / (mu_i + mu_j) [Pa s]: the interface viscosity of two phases (Morris 2000)."""
    return 2.0 * mu_i * mu_j / (mu_i + mu_j)


@wp.func
def pair_conductance(diffusivity: float, rho_i: float, rho_j: float, inv_n_i: float, inv_n_j: float, r_ij: wp.vec3,
                     grad_w: wp.vec3, eta2: float) -> float:
    """Seed, nonlocal diffusion eq.: kappa_ij = -D (rho_i + rho_j) (r_ij . grad W_ij) / ((r_ij^2 + eta^2)
    n_i n_j) [kg/s]; m_i dC_i/dt = -sum_j kappa_ij (C_i - C_j)."""
    return -diffusivity * (rho_i + rho_j) * wp.dot(r_ij, grad_w) * inv_n_i * inv_n_j / (wp.dot(r_ij, r_ij) + eta2)


@wp.func
def random_pair_force(gamma: float, amplitude: float, xi: wp.vec4, sign: float, axes: wp.vec3) -> wp.vec3:
    """Fluctuation-dissipation partner of the pair friction: sqrt(2 kB T gamma / dt) xi_ij [N]
    along the active axes, with ``amplitude`` = sqrt(2 kB T / dt) [sqrt(J/s)] taken once per
    particle (kB T gamma alone falls below float32's normal range near the cut-off)."""
    return (sign * amplitude * wp.sqrt(gamma)) * wp.cw_mul(wp.vec3(xi[0], xi[1], xi[2]), axes)


@wp.func
def random_diffusion_flux(kappa: float, solute_mass: float, c_i: float, c_j: float, dt: float, xi: float,
                          sign: float) -> float:
    """Random solute mass flux of the pair [kg/s]: sqrt(2 m0 C(1 - C) kappa_ij / dt) xi_ij, C the pair mean."""
    c = 0.5 * (c_i + c_j)
    return sign * wp.sqrt(2.0 * solute_mass * wp.max(c * (1.0 - c), 0.0) * kappa / dt) * xi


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
         phase: wp.array(dtype=wp.int32), phase_solid: wp.array(dtype=wp.int32), clock_dt: wp.array(dtype=float),
         clock_step: wp.array(dtype=wp.int32), pid: wp.array(dtype=wp.int32), fault: wp.array(dtype=wp.int32)):
    """Velocity Verlet half kick v += dt/2 a of the fluid particles, with compensated (Kahan)
    summation: ``v_carry`` keeps the rounding error of float32 v, which would otherwise bias
    slow viscous transients made of many small increments."""
    i = wp.tid()
    if phase_solid[phase[i]] != 0:
        return
    dv = 0.5 * clock_dt[0] * a[i] - v_carry[i]
    vi = v[i] + dv
    if not (wp.isfinite(vi[0]) and wp.isfinite(vi[1]) and wp.isfinite(vi[2])):
        record_fault(fault, clock_step[0], pid[i], FAULT_NAN)
    v_carry[i] = (vi - v[i]) - dv
    v[i] = vi


@wp.kernel
def drift(x: wp.array(dtype=wp.vec3), v: wp.array(dtype=wp.vec3), clock_dt: wp.array(dtype=float),
          clock_step: wp.array(dtype=wp.int32), box: Box, x_built: wp.array(dtype=wp.vec3), half_skin: float,
          pid: wp.array(dtype=wp.int32), fault: wp.array(dtype=wp.int32)):
    """Velocity Verlet drift x += dt v (walls move with their prescribed velocity), periodic wrap;
    the Verlet list stays valid while no particle has moved half the skin since it was built."""
    i = wp.tid()
    xi = x[i] + clock_dt[0] * v[i]
    if outside_box(xi, box):
        record_fault(fault, clock_step[0], pid[i], FAULT_LEFT_DOMAIN)
    xi = wrap_periodic(xi, box)
    if wp.length(minimum_image(xi - x_built[i], box)) > half_skin:
        record_fault(fault, clock_step[0], pid[i], FAULT_STALE_LIST)
    x[i] = xi


@wp.kernel
def advance_clock(clock_step: wp.array(dtype=wp.int32)):
    """The step counter (the noise's counter) moves on by one."""
    clock_step[0] = clock_step[0] + 1


def make_fluid_kernels(*, shape, shape_dq, terms: Terms):
    """Density, force and lattice-moment kernels with only the switched-on terms compiled in.

    ``shape``/``shape_dq`` are the smoothing kernel's Warp functions (kernels.smoothing).
    Returns (number_density, equation_of_state, wall_pressure, acceleration, viscous_moment, pair_virial).
    """
    eos = terms.eos
    viscous, body_force, walls = terms.viscous, terms.body_force, terms.walls
    thermal, diffusion, diffusion_noise = terms.thermal_noise, terms.diffusion, terms.diffusion_noise
    phase_viscosity, continuity = terms.phase_viscosity, terms.continuity
    pairwise = bool(terms.pairwise)
    phi = SHAPES[terms.pairwise or "cosine"]

    @wp.func
    def kernel_value(r: float, m: FluidModel) -> float:
        return m.w_norm * wp.static(shape)(r * m.inv_support)

    @wp.func
    def kernel_gradient(r_ij: wp.vec3, r: float, m: FluidModel) -> wp.vec3:
        return (m.grad_norm / r * wp.static(shape_dq)(r * m.inv_support)) * r_ij  # one division per pair

    @wp.kernel(module="unique", enable_backward=False)
    def number_density(nbr: wp.array2d(dtype=wp.int32), nbr_count: wp.array(dtype=wp.int32), cluster: int,
                       x: wp.array(dtype=wp.vec3), mass: wp.array(dtype=float), phase: wp.array(dtype=wp.int32),
                       phase_solid: wp.array(dtype=wp.int32), phase_rho0: wp.array(dtype=float), box: Box,
                       m: FluidModel, n: wp.array(dtype=float), rho: wp.array(dtype=float), p: wp.array(dtype=float)):
        # seed, SPH discretization: n_i = sum_j W(r_i - r_j), rho_i = m_i n_i, P_i = P(rho_i)
        i = wp.tid()
        if phase_solid[phase[i]] != 0:
            return
        xi = x[i]
        s = kernel_value(0.0, m)  # self
        c = i // cluster
        for k in range(nbr_count[c]):
            j = nbr[k, c]
            r = wp.length(minimum_image(xi - x[j], box))
            if r < m.support and j != i:
                s += kernel_value(r, m)
        n[i] = s
        rho[i] = mass[i] * s
        p[i] = pressure_from_density(rho[i] / phase_rho0[phase[i]], m, wp.static(eos))

    @wp.kernel(module="unique", enable_backward=False)
    def equation_of_state(n: wp.array(dtype=float), mass: wp.array(dtype=float), phase: wp.array(dtype=wp.int32),
                          phase_solid: wp.array(dtype=wp.int32), phase_rho0: wp.array(dtype=float), m: FluidModel,
                          rho: wp.array(dtype=float), p: wp.array(dtype=float)):
        # rho_i = m_i n_i, P_i = P(rho_i) from the current n
        i = wp.tid()
        if phase_solid[phase[i]] != 0:
            return
        rho[i] = mass[i] * n[i]
        p[i] = pressure_from_density(rho[i] / phase_rho0[phase[i]], m, wp.static(eos))

    @wp.kernel(module="unique", enable_backward=False)
    def wall_pressure(nbr: wp.array2d(dtype=wp.int32), nbr_count: wp.array(dtype=wp.int32), cluster: int,
                      x: wp.array(dtype=wp.vec3), rho: wp.array(dtype=float), phase: wp.array(dtype=wp.int32),
                      phase_solid: wp.array(dtype=wp.int32), box: Box, m: FluidModel, p: wp.array(dtype=float)):
        # Adami, Hu and Adams (2012, JCP 231, 7057): P_w = sum_f (P_f + rho_f g . (x_w - x_f)) W_wf / sum_f W_wf, the
        # fluid's pressure field (with its hydrostatic part) carried into the wall, so that fluid near a
        # wall feels the pressure's tangential gradient as in the bulk
        i = wp.tid()
        if phase_solid[phase[i]] == 0:
            return
        xi = x[i]
        s = float(0.0)
        weight = float(0.0)
        c = i // cluster
        for k in range(nbr_count[c]):
            j = nbr[k, c]
            if j == i:  # the cluster's list holds its own members
                continue
            if phase_solid[phase[j]] != 0:
                continue
            r_ij = minimum_image(xi - x[j], box)
            r = wp.length(r_ij)
            if r < m.support:
                w = kernel_value(r, m)
                s += (p[j] + rho[j] * wp.dot(m.g, r_ij)) * w
                weight += w
        if weight > 0.0:
            p[i] = s / weight

    # at most 64 registers: with the random stress and two phases the pass needs 79-82 (sm_90), which
    # leaves 2-3 blocks of 256 threads per SM; at 64 it keeps the deterministic pass's 4, for 8 more
    # instructions of spill code
    @wp.kernel(module="unique", enable_backward=False, cuda_max_registers=64)
    def acceleration(nbr: wp.array2d(dtype=wp.int32), nbr_count: wp.array(dtype=wp.int32), cluster: int,
                     x: wp.array(dtype=wp.vec3), v: wp.array(dtype=wp.vec3), mass: wp.array(dtype=float),
                     n: wp.array(dtype=float), rho: wp.array(dtype=float), p: wp.array(dtype=float),
                     phase: wp.array(dtype=wp.int32), phase_solid: wp.array(dtype=wp.int32),
                     wall_normal: wp.array(dtype=wp.vec3), wall_depth: wp.array(dtype=float),
                     pid: wp.array(dtype=wp.int32), conc: wp.array(dtype=float), box: Box, m: FluidModel,
                     clock_dt: wp.array(dtype=float), clock_step: wp.array(dtype=wp.int32),
                     strength: wp.array2d(dtype=float), phase_mu: wp.array(dtype=float), a: wp.array(dtype=wp.vec3),
                     dcdt: wp.array(dtype=float), dndt: wp.array(dtype=float)):
        # seed, SPH discretization: dv_i/dt = -sum_j (T_j/n_j^2 + T_i/n_i^2) . grad W_ij / m_i (pressure,
        # viscous and random stress) + pairwise forces + g; dC_i/dt from the nonlocal diffusion equation
        i = wp.tid()
        dt = clock_dt[0]
        step = clock_step[0]
        if phase_solid[phase[i]] != 0:
            return
        xi = x[i]
        vi = v[i]
        inv_ni = 1.0 / n[i]
        inv_mi = 1.0 / mass[i]
        coef_i = pressure_per_n2m(p[i], inv_ni, inv_mi)
        acc = wp.vec3(0.0)  # pressure part [m/s^2]
        force = wp.vec3(0.0)  # pair forces (viscous, random, pairwise) [N], divided by m_i once at the end
        flux = float(0.0)  # solute mass rate into i [kg/s]
        dn = float(0.0)  # dn_i/dt [1/(m^d s)]
        amplitude = float(0.0)
        if wp.static(thermal):
            amplitude = wp.sqrt(2.0 * m.kT / dt)
        c = i // cluster
        for k in range(nbr_count[c]):
            j = nbr[k, c]
            if j == i:  # the cluster's list holds its own members
                continue
            r_ij = minimum_image(xi - x[j], box)
            r = wp.length(r_ij)
            if r >= m.support:
                continue
            grad_w = kernel_gradient(r_ij, r, m)
            if wp.static(pairwise):
                if r < m.h_int:
                    force += pairwise_force(strength[phase[i], phase[j]], wp.static(phi)(r * m.inv_h_int), r_ij, r)
            pj = float(0.0)
            inv_nj = float(0.0)
            v_ij = wp.vec3(0.0)
            solid = False
            if wp.static(walls):
                solid = phase_solid[phase[j]] != 0
            if solid:
                # wall particle j seen from fluid particle i: n mirrored, v extrapolated through the wall plane
                normal = wall_normal[j]
                d_j = wall_depth[j]
                d_i = wp.max(wp.dot(r_ij, normal) - d_j, m.wall_dmin)
                inv_nj = inv_ni
                pj = p[j]  # the fluid's pressure field extrapolated into the wall (wall_pressure)
                v_ij = wall_ghost_velocity_difference(vi, v[j], d_i, d_j, normal, m)
            else:
                inv_nj = 1.0 / n[j]
                pj = p[j]
                v_ij = vi - v[j]
            acc += pressure_acceleration(coef_i, pressure_per_n2m(pj, inv_nj, inv_mi), grad_w)
            if wp.static(continuity):  # seed, continuity equation: dn_i/dt = sum_j (v_i - v_j) . grad W_ij
                dn += wp.dot(v_ij, grad_w)
            noise = wp.vec4(0.0)
            sign = float(0.0)
            if wp.static(thermal or diffusion_noise):
                if not solid:  # walls are deterministic
                    noise = pair_noise(pid[i], pid[j], step, 0, m.key)  # xyz: momentum, w: solute
                    sign = wp.where(pid[i] < pid[j], 1.0, -1.0)
            if wp.static(viscous):
                mu = m.mu
                if wp.static(phase_viscosity):
                    mu = phase_mu[phase[i]]
                    if not solid:
                        mu = pair_viscosity(mu, phase_mu[phase[j]])
                gamma = pair_friction(mu, inv_ni, inv_nj, r_ij, grad_w, m.eta2)
                force -= gamma * v_ij
                if wp.static(thermal):
                    force += random_pair_force(gamma, amplitude, noise, sign, m.axes)
            if wp.static(diffusion):
                if not solid:  # walls are impermeable
                    kappa = pair_conductance(m.diffusivity, rho[i], rho[j], inv_ni, inv_nj, r_ij, grad_w, m.eta2)
                    flux -= kappa * (conc[i] - conc[j])
                    if wp.static(diffusion_noise):
                        flux += random_diffusion_flux(kappa, m.solute_mass, conc[i], conc[j], dt, noise[3], sign)
        acc += force * inv_mi
        if wp.static(body_force):
            acc += m.g
        a[i] = acc
        if wp.static(diffusion):
            dcdt[i] = flux * inv_mi
        if wp.static(continuity):
            dndt[i] = dn

    @wp.kernel(module="unique", enable_backward=False)
    def viscous_moment(nbr: wp.array2d(dtype=wp.int32), nbr_count: wp.array(dtype=wp.int32), cluster: int,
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
        c = i // cluster
        for k in range(nbr_count[c]):
            j = nbr[k, c]
            if j == i:  # the cluster's list holds its own members
                continue
            r_ij = minimum_image(xi - x[j], box)
            r = wp.length(r_ij)
            if r >= m.support:
                continue
            r2 = r * r
            nj = n[i]
            if phase_solid[phase[j]] == 0:
                nj = n[j]
            s -= wp.dot(r_ij, kernel_gradient(r_ij, r, m)) * r2 / ((r2 + m.eta2) * nj)
        moment[i] = s / dim

    @wp.kernel(module="unique", enable_backward=False)
    def pair_virial(nbr: wp.array2d(dtype=wp.int32), nbr_count: wp.array(dtype=wp.int32), cluster: int,
                    x: wp.array(dtype=wp.vec3), mass: wp.array(dtype=float), n: wp.array(dtype=float),
                    p: wp.array(dtype=float),
                    phase: wp.array(dtype=wp.int32), phase_solid: wp.array(dtype=wp.int32),
                    strength: wp.array2d(dtype=float), box: Box, m: FluidModel, virial: wp.array(dtype=wp.vec3)):
        # seed, slide 20 (Hardy/Irving-Kirkwood): diagonal of (1/2) sum_j r_ij (x) F_ij over the SPH
        # pressure and pairwise forces between fluid particles [J]
        i = wp.tid()
        if phase_solid[phase[i]] != 0:
            return
        xi = x[i]
        inv_m = 1.0 / mass[i]
        coef_i = pressure_per_n2m(p[i], 1.0 / n[i], inv_m)
        w = wp.vec3(0.0)
        c = i // cluster
        for k in range(nbr_count[c]):
            j = nbr[k, c]
            if j == i:  # the cluster's list holds its own members
                continue
            if phase_solid[phase[j]] != 0:
                continue
            r_ij = minimum_image(xi - x[j], box)
            r = wp.length(r_ij)
            if r >= m.support:
                continue
            coef_j = pressure_per_n2m(p[j], 1.0 / n[j], inv_m)
            f = mass[i] * pressure_acceleration(coef_i, coef_j, kernel_gradient(r_ij, r, m))
            if wp.static(pairwise):
                if r < m.h_int:
                    f += pairwise_force(strength[phase[i], phase[j]], wp.static(phi)(r * m.inv_h_int), r_ij, r)
            w += 0.5 * wp.cw_mul(r_ij, f)
        virial[i] = w

    return number_density, equation_of_state, wall_pressure, acceleration, viscous_moment, pair_virial


@wp.kernel
def euler_step(y: wp.array(dtype=float), dydt: wp.array(dtype=float), phase: wp.array(dtype=wp.int32),
               phase_solid: wp.array(dtype=wp.int32), clock_dt: wp.array(dtype=float)):
    """Explicit Euler y += dt dy/dt of the fluid particles (concentration C, or n by the continuity equation)."""
    i = wp.tid()
    if phase_solid[phase[i]] == 0:
        y[i] = y[i] + clock_dt[0] * dydt[i]
