"""The solute's operators at solid walls and its buoyancy (seed: the stochastic advection-diffusion
equation, its nonlocal Dirichlet volume constraint; the Boussinesq body force)."""

import warp as wp

from warpsph.kernels.arithmetic import root

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation


@wp.func
def random_wall_flux(kappa: float, solute_mass: float, c_i: float, c_wall: float) -> float:
    """The random solute flux of a fluid-wall pair times (dt / 2)^(1/2) [kg/s^(1/2)]: (m0 C(1 - C)
    kappa_ij)^(1/2), C the pair mean, kappa_ij the pair's conductance to the ghost (seed: covariance
    2 m0 D C(1 - C) rho)."""
    c = 0.5 * (c_i + c_wall)
    return root(solute_mass * wp.max(c * (1.0 - c), 0.0) * kappa)


@wp.func
def boussinesq_acceleration(g: wp.vec3, beta: float, c: float, c_ref: float) -> wp.vec3:
    """Buoyancy, rho = rho0 (1 + beta (C - C_ref)) in the Boussinesq form: g beta (C - C_ref) [m/s^2]."""
    return (beta * (c - c_ref)) * g
