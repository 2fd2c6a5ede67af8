"""Weakly compressible SPH in number-density form (the seed's "SPH discretization" slide).

Operators, one function each, named after the physics; the term modules (warpsph.terms) call
them from the passes they join.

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

import warp as wp

from warpsph.kernels.arithmetic import divide, root

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation


@wp.func
def linear_pressure(rho_ratio: float, rho0: float, c2: float, p_background: float) -> float:
    """Weakly compressible equation of state at rho / rho0_k = rho_ratio: K (rho_ratio - 1) + P_b [Pa],
    K = rho0 c^2 the bulk modulus every phase shares."""
    return rho0 * c2 * (rho_ratio - 1.0) + p_background


@wp.func
def tait_pressure(rho_ratio: float, rho0: float, c2: float, gamma: float, p_background: float) -> float:
    """Tait equation of state (K / gamma) (rho_ratio^gamma - 1) + P_b [Pa] (Monaghan 1994), K = rho0 c^2."""
    return rho0 * c2 / gamma * (wp.pow(rho_ratio, gamma) - 1.0) + p_background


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
    return divide(-2.0 * mu * wp.dot(r_ij, grad_w) * inv_n_i * inv_n_j, wp.dot(r_ij, r_ij) + eta2)


@wp.func
def along_pair(v: wp.vec3, r_ij: wp.vec3) -> wp.vec3:
    """(v . e_ij) e_ij, e_ij = r_ij / |r_ij|: the part of v along the pair (the central form of the
    viscous friction, F_ij = -(d + 2) gamma_ij (v_ij . e_ij) e_ij, whose continuum limit is
    mu lap v + 2 mu grad div v: the symmetric stress, angular momentum conserved pair by pair)."""
    return divide(wp.dot(v, r_ij), wp.dot(r_ij, r_ij)) * r_ij


@wp.func
def pair_viscosity(mu_i: float, mu_j: float) -> float:
    """Harmonic mean 2 mu_i mu_j / (mu_i + mu_j) [Pa s]: the interface viscosity of two phases (Morris 2000)."""
    return 2.0 * mu_i * mu_j / (mu_i + mu_j)


@wp.func
def pair_conductance(diffusivity: float, rho_i: float, rho_j: float, inv_n_i: float, inv_n_j: float, r_ij: wp.vec3,
                     grad_w: wp.vec3, eta2: float) -> float:
    """Seed, nonlocal diffusion eq.: kappa_ij = -D (rho_i + rho_j) (r_ij . grad W_ij) / ((r_ij^2 + eta^2)
    n_i n_j) [kg/s]; m_i dC_i/dt = -sum_j kappa_ij (C_i - C_j)."""
    return divide(-diffusivity * (rho_i + rho_j) * wp.dot(r_ij, grad_w) * inv_n_i * inv_n_j, wp.dot(r_ij, r_ij) + eta2)


@wp.func
def random_pair_force(gamma: float, amplitude: float, xi: wp.vec4, sign: float, axes: wp.vec3) -> wp.vec3:
    """Fluctuation-dissipation partner of the pair friction: sqrt(2 kB T gamma / dt) xi_ij [N]
    along the active axes, with ``amplitude`` = sqrt(2 kB T / dt) [sqrt(J/s)] taken once per
    particle (kB T gamma alone falls below float32's normal range near the cut-off)."""
    return (sign * amplitude * root(gamma)) * wp.cw_mul(wp.vec3(xi[0], xi[1], xi[2]), axes)


@wp.func
def random_central_force(gamma: float, amplitude: float, xi: float, r_ij: wp.vec3, r: float) -> wp.vec3:
    """Fluctuation-dissipation partner of the central friction -gamma (v_ij . e_ij) e_ij:
    sqrt(2 kB T gamma / dt) xi_ij e_ij [N], one number per pair, xi_ji = xi_ij (e_ji = -e_ij makes
    the force antisymmetric; ``amplitude`` as above)."""
    return (amplitude * root(gamma) * divide(xi, r)) * r_ij


@wp.func
def random_diffusion_flux(kappa: float, solute_mass: float, c_i: float, c_j: float, dt: float, xi: float,
                          sign: float) -> float:
    """Random solute mass flux of the pair [kg/s]: sqrt(2 m0 C(1 - C) kappa_ij / dt) xi_ij, C the pair mean."""
    c = 0.5 * (c_i + c_j)
    return sign * root(divide(2.0 * solute_mass * wp.max(c * (1.0 - c), 0.0) * kappa, dt)) * xi


@wp.func
def ghost_friction_ratio(d_i: float, d_j: float) -> float:
    """Morris et al. (1997): the ghost velocity of solid particle j mirrors fluid particle i's
    through the wall, v_i - v_j = (1 + d_j / d_i) (v_i - V_j) for a linear profile (d_i, d_j the
    distances of i and j to the wall plane), so the pair friction on v_i - V_j is gamma_ij times this."""
    return 1.0 + divide(d_j, d_i)


@wp.func
def wall_reference_velocity(v_wall: wp.vec3, d_i: float, d_j: float, normal: wp.vec3, drive: wp.vec3,
                            nu: float) -> wp.vec3:
    """The velocity the wall friction of pair (i, j) pulls v_i to [m/s]: V_j, less the curvature of
    the profile, so that the ghost is exact for u(y) = a y + c y^2 with u(0) = V (no slip) and nu u''
    = -drive_t, the momentum balance at the wall (drive = g - a_wall): gamma_ij (1 + d_j / d_i)
    (v_i - v_ref) = gamma_ij (v_i - v_ghost) with v_ref = V - d_i d_j / (2 nu) drive_t."""
    drive_t = drive - wp.dot(drive, normal) * normal
    return v_wall - divide(d_i * d_j, 2.0 * nu) * drive_t


NAVIER_INVERSE_SLIP_MAX = wp.constant(1.0e30)  # [1/m]: 1 / l of a no-slip wall (l = 0)


@wp.func
def navier_inverse_slip(inv_slip: float, curvature: float, d_i: float) -> float:
    """1 / l_eff [1/m] along a principal direction of curvature kappa (> 0 where the solid is convex)
    of a wall of slip length l: the viscous term's Laplacian form mu div grad v has, on a curved
    wall, the boundary flux mu dv_t/dn = mu (1 / l + kappa) v_t where the Navier condition on the
    stress mu (dv_t/dn - kappa v_t) = beta v_t holds, so the wall acts with l_eff = l / (1 + kappa l)
    (a cylinder at free slip: l_eff = a; a concave wall with l > 1 / |kappa|: l_eff < 0, a wall that
    drives the fluid along, as rigid rotation in a free-slip container needs); at most
    NAVIER_INVERSE_SLIP_MAX (l = 0), and at least -1 / (2 d_i), d_i the fluid particle's distance to
    the wall (a wall curved more tightly than the kernel resolves)."""
    return wp.clamp(inv_slip + curvature, -0.5 / d_i, NAVIER_INVERSE_SLIP_MAX)


@wp.func
def navier_friction_ratio(d_i: float, d_j: float, inv_slip: float) -> float:
    """Pan, Bao and Tartakovsky (2014): the Navier wall tau . n = beta v_w (beta = mu / l) as the
    continuous boundary force -beta v_w delta_S, delta_S = 2 sum_j V_j (-grad W_ij . n_j) over the
    solid; with the wall's velocity v_w = l v_i / (l + d_i) from the Robin condition and -grad W_ij
    . n_j = (-W'/r) (d_i + d_j), pair j's share is gamma_ij (d_i + d_j) / (d_i + l) on (v_i - V_j)_t,
    here with 1 / l (``inv_slip``, from navier_inverse_slip): Morris's ghost (1 + d_j / d_i) at l = 0,
    nothing at l = inf."""
    return (d_i + d_j) * inv_slip / (1.0 + d_i * inv_slip)


@wp.func
def navier_curvature_flow(d_i: float, d_j: float, inv_slip: float, drive_t: wp.vec3, nu: float) -> wp.vec3:
    """The curvature part of the Navier ghost [m/s], times navier_friction_ratio's 1 / (d_i + l):
    the profile u(y) = u_w + a y + c y^2 with u_w = l a and nu u'' = -drive_t, carried to the ghost at
    -d_j, makes the pair's friction ratio (v_i - v_ref) with v_ref = V - (d_i d_j + l (d_j - d_i)) /
    (2 nu) drive_t; returns ratio (v_ref - V), finite at l = inf (free slip keeps the curvature)."""
    return (-(d_i + d_j) * (d_i * d_j * inv_slip + d_j - d_i) / ((1.0 + d_i * inv_slip) * 2.0 * nu)) * drive_t


@wp.func
def extrapolated_wall_pressure(p_f: float, rho_f: float, g: wp.vec3, r_wf: wp.vec3) -> float:
    """Adami, Hu and Adams (2012, JCP 231, 7057): the fluid pressure P_f carried to a wall particle
    at x_f + r_wf with its hydrostatic part, P_f + rho_f g . r_wf [Pa]; the wall's pressure is its
    kernel-weighted mean over the fluid around it."""
    return p_f + rho_f * wp.dot(g, r_wf)


@wp.func
def shift_stress_weights(a_i: float, a_j: float, inv_n_i: float, inv_n_j: float, inv_m_i: float) -> wp.vec2:
    """Adami, Hu and Adams (2013), eq. 18: the pair's share of (1 / rho) div(rho v (x) du) of
    particles that drift at v + du, (1/m_i) (V_i^2 + V_j^2) (A_i + A_j) / 2 . grad W_ij with
    V = 1/n and A . grad W = rho v (du . grad W), as c_i v_i + c_j v_j: the weights (c_i, c_j) from
    a = rho (du . grad W_ij) of each particle [kg m^-d ...]; antisymmetric per pair, so momentum
    is conserved."""
    c = 0.5 * (inv_n_i * inv_n_i + inv_n_j * inv_n_j) * inv_m_i
    return wp.vec2(c * a_i, c * a_j)


@wp.func
def shifting_weight(w: float, inv_w_dx: float) -> float:
    """Monaghan's anti-clumping factor 1 + R (W_ij / W(dx))^4, R = 0.2 (Lind et al. 2012, eq. 13):
    it weighs close pairs more in the concentration gradient that the shift descends."""
    q = w * inv_w_dx
    q2 = q * q
    return 1.0 + 0.2 * q2 * q2


@wp.func
def density_diffusion_rate(coef: float, n_i: float, n_j: float, inv_n_j: float, r_ij: wp.vec3, grad_w: wp.vec3,
                           eta2: float) -> float:
    """Molteni and Colagrossi (2009) delta-SPH term of the continuity equation in number density,
    dn_i/dt += delta h c sum_j 2 (n_i - n_j) (r_ij . grad W_ij) / (r_ij^2 + eta^2) V_j, with
    coef = delta h c [m^2/s]: a Laplacian of n that damps its acoustic noise."""
    return divide(2.0 * coef * (n_i - n_j) * wp.dot(r_ij, grad_w) * inv_n_j, wp.dot(r_ij, r_ij) + eta2)
