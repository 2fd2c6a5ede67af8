"""PF-SPH parameterisation: lambda integrals, s_ab from sigma and theta0, Young's law (issue 5, part)."""

import functools
import math

import numpy as np
import pytest

from warpsph.measure import contact_angle
from warpsph.pairwise_parameters import interfacial_tension, pairwise_strengths, shape_moment, shape_values
from warpsph.params import ParameterError


def test_cosine_moments_match_the_references():
    # ../shared/REFERENCES.md, checked numerically: lambda_2,3,4 = -0.193095, -0.142703, -0.107862 h^(p+1)
    for p, ref in ((2, -0.193095), (3, -0.142703), (4, -0.107862)):
        assert abs(shape_moment("cosine", p, 1.0) - ref) < 2e-6
        assert abs(shape_moment("cosine", p, 2.0) / 2.0 ** (p + 1) - ref) < 2e-6  # scales as h^(p+1)


@functools.cache
def gauss_legendre(n: int) -> tuple:
    """Gauss-Legendre nodes and weights on [-1, 1], computed once (an eigenvalue problem of order n)."""
    return np.polynomial.legendre.leggauss(n)


def contact_energy(s_ab: float, n_a: float, n_b: float, h: float, dim: int, shape: str) -> float:
    """Interaction energy per unit area (length in 2D) E_ab of a half-space of phase a (number
    density n_a) touching one of phase b, by direct quadrature of the pair potential
    U(r) = s_ab int_r^h phi (F = -dU/dr = s_ab phi): E_ab = n_a n_b int_0^h u dA(u) with dA(u) the
    integral of U over the plane at distance u (2D: a line, Gauss-Legendre in x; 3D: a plane,
    Gauss-Legendre in the in-plane radius with weight 2 pi rho). The specific interfacial energy
    is T_ab = -E_ab / 2 (separating a uniform phase across a plane costs -E_aa and makes two
    surfaces). Nothing here uses the lambda moments or the T_ab formula of warpsph.pairwise_parameters."""
    z = np.linspace(0.0, h, 40001)
    phi = shape_values(shape, z, h)
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (phi[1:] + phi[:-1]) * np.diff(z))])
    potential = s_ab * (cumulative[-1] - cumulative)  # U(z) = s int_z^h phi

    def U(r):
        return np.interp(r, z, potential, right=0.0)

    nodes, weights = gauss_legendre(400)
    u, wu = 0.5 * h * (nodes + 1), 0.5 * h * weights  # distance from the plane, 0 ... h
    t, wt = 0.5 * h * (nodes + 1), 0.5 * h * weights  # in-plane distance, 0 ... h (both sides in 2D)
    r = np.sqrt(u[:, None] ** 2 + t[None, :] ** 2)
    in_plane = (2 * wt if dim == 2 else 2 * math.pi * t * wt)[None, :]
    return n_a * n_b * float(np.sum(wu[:, None] * u[:, None] * in_plane * U(r)))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("shape", ["cosine", "gaussian"])
@pytest.mark.parametrize("theta0", [30.0, 90.0, 150.0])
def test_strengths_reproduce_sigma_and_youngs_law(dim, shape, theta0):
    # s_ab from sigma and theta0 (warpsph.pairwise_parameters), checked against the interfacial energies of
    # the pair potential itself by direct quadrature (contact_energy): sigma_ab = T_aa + T_bb - 2 T_ab
    # and Young's law sigma_ab cos(theta0) = sigma_sb - sigma_sa. The quadrature's own error (400 x
    # 400 Gauss points over the kink of U at r = h_int): sigma within 5e-8 (measured), so 1e-6; a
    # shape moment of the wrong order or a wrong dimension's prefactor is off by 10% or more. The
    # seed's symmetric split of s_sa, s_sb is exact up to the fluid-fluid cross strength ratio 1e-4
    # (measured: Young's law 1.0e-4 relative)
    n, h = (1e12 if dim == 3 else 1e8), 4e-6
    f = pairwise_strengths(sigma=0.05, theta0_deg=theta0, n=n, n_solid=n, h_int=h, dim=dim, shape=shape)
    T = np.array([[-0.5 * contact_energy(f.s[a, b], n, n, h, dim, shape) for b in range(3)] for a in range(3)])
    sigma = T.diagonal()[:, None] + T.diagonal()[None, :] - 2 * T
    assert abs(sigma[0, 1] / 0.05 - 1) < 1e-6
    young = 0.05 * math.cos(math.radians(theta0))
    assert abs((sigma[2, 1] - sigma[2, 0]) - young) < 2e-4 * 0.05
    assert np.allclose(interfacial_tension(f.s, np.array([n, n, n]), h, dim, shape), sigma, rtol=1e-4, atol=1e-9)


@pytest.mark.parametrize("kw, message", [
    ({"theta0_deg": 0.0}, r"'theta0' = 0.0 degrees is not allowed: must be in \(0, 180\)"),
    ({"theta0_deg": 180.0}, r"'theta0' = 180.0 degrees"),
    ({"sigma": -1.0}, r"'sigma' = -1.0 is not allowed: must be >= 0"),
    ({"shape": "lorentz"}, r"'shape' = 'lorentz' is not allowed: must be one of cosine, gaussian"),
])
def test_bad_multiphase_parameters(kw, message):
    args = {"sigma": 0.05, "theta0_deg": 60.0, "n": 1e12, "n_solid": 1e12, "h_int": 4e-6, "dim": 3, **kw}
    with pytest.raises(ParameterError, match=message):
        pairwise_strengths(**args)


@pytest.mark.parametrize("shape", ["cosine", "gaussian"])
def test_facing_half_lattices_hold_the_seeds_interaction_energy(shape):
    # 2D, spacing 1, h_int = 4.5: the pair energy U(r) = int_r^h_int phi of a fluid half-lattice (rows
    # at y = k + 1/2) with a wall half-lattice (rows at -(l + 1/2)), per unit wall length, against
    # the continuum energy of two half-planes, -2 T = (2/3) n^2 lambda_3 (s = 1), which the seed's
    # T_ab and hence s_sa, s_sb rest on. Measured: 0.976 (cosine), 1.020 (gaussian). The 3% bound is
    # the lattice error of a cut-off of 4.5 spacings; misplacing the rows by one spacing gives 1.4-1.8,
    # and the contact angles' 10-25% deficit in cos(theta) (README) would need 0.75-0.9.
    h = 4.5
    z = np.linspace(0.0, h, 20001)
    phi = shape_values(shape, z, h)
    tail = np.concatenate([[0.0], np.cumsum(0.5 * (phi[1:] + phi[:-1]) * np.diff(z))])
    tail = tail[-1] - tail  # int_z^h phi
    i = np.arange(-5, 6)
    energy = sum(np.interp(np.sqrt(i**2 + (k + l + 1.0) ** 2), z, tail, right=0.0).sum()
                 for k in range(5) for l in range(5))
    assert abs(energy / ((2 / 3) * shape_moment(shape, 3, h)) - 1) < 0.03


@pytest.mark.parametrize("dim,theta", [(2, 30.0), (2, 90.0), (2, 150.0), (3, 60.0), (3, 120.0)])
def test_contact_angle_of_an_ideal_lattice_cap(dim, theta):
    # The measurement itself, at the contact-angle study's sizes (drop of R = 20 dx in 2D, 10 dx
    # in 3D): lattice particles inside a circular (spherical) cap of angle theta on the wall y = 0
    # are fluid a; the circle (sphere) fit to the a-b interface midpoints above h_int = 4.5 dx,
    # mean of three placements against the lattice, reads within 1 degree of theta (measured
    # 30.2, 90.3, 150.3 in 2D; 60.7, 120.2 in 3D; the tolerance, 2, is twice the largest of those
    # errors). A wrong sign or a fit through the wall layer is off by tens of degrees; smaller
    # drops read high (R = 12 dx, 30 degrees: 34.7).
    dx, size = 1e-5, (20 if dim == 2 else 10)
    n = {2: 240 if theta < 45 else 120, 3: 48}[dim]
    axes = [np.arange(n), np.arange(48 if dim == 2 else 28)] + ([np.arange(n)] if dim == 3 else [])
    x = (np.array(np.meshgrid(*axes, indexing="ij")).reshape(dim, -1).T + 0.5) * dx
    t, c = math.radians(theta), math.cos(math.radians(theta))
    if dim == 2:  # the cap has the area of a half-disk (volume of a half-ball) of radius size dx
        radius = size * dx * math.sqrt(math.pi / 2 / (t - math.sin(t) * c))
    else:
        radius = size * dx * (2 / ((1 - c) ** 2 * (2 + c))) ** (1 / 3)
    rng = np.random.default_rng(0)
    angles = []
    for _ in range(3):
        centre = (n / 2 + rng.uniform(-0.5, 0.5, dim)) * dx
        centre[1] = -c * radius
        phase = np.where(np.linalg.norm(x - centre, axis=1) < radius, 0, 1)
        angles.append(contact_angle(x, phase, 0, 1, dx, 0.0, 4.5 * dx, n * dx))
    print(f"\n{dim}D ideal cap theta = {theta:g}: measured {np.round(angles, 1)}")
    assert abs(np.mean(angles) - theta) < 2.0
