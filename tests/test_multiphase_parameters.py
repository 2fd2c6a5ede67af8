"""PF-SPH parameterisation: lambda integrals, s_ab from sigma and theta0, Young's law (issue 5, part)."""

import math

import numpy as np
import pytest

from warpsph.multiphase import interfacial_tension, pairwise_strengths, shape_moment
from warpsph.params import ParameterError


def test_cosine_moments_match_the_references():
    # ../shared/REFERENCES.md, checked numerically: lambda_2,3,4 = -0.193095, -0.142703, -0.107862 h^(p+1)
    for p, ref in ((2, -0.193095), (3, -0.142703), (4, -0.107862)):
        assert abs(shape_moment("cosine", p, 1.0) - ref) < 2e-6
        assert abs(shape_moment("cosine", p, 2.0) / 2.0 ** (p + 1) - ref) < 2e-6  # scales as h^(p+1)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("shape", ["cosine", "gaussian"])
@pytest.mark.parametrize("theta0", [30.0, 90.0, 150.0])
def test_strengths_reproduce_sigma_and_youngs_law(dim, shape, theta0):
    n = 1e12 if dim == 3 else 1e8
    f = pairwise_strengths(sigma=0.05, theta0_deg=theta0, n=n, n_solid=n, h_int=4e-6, dim=dim, shape=shape)
    sig = interfacial_tension(f.s, np.array([n, n, n]), 4e-6, dim, shape)
    assert abs(sig[0, 1] - 0.05) < 1e-12
    young = sig[0, 1] * math.cos(math.radians(theta0))
    # the seed's symmetric split is exact up to the fluid-fluid cross strength ratio 1e-4
    assert abs((sig[2, 1] - sig[2, 0]) - young) < 2e-4 * 0.05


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
    from warpsph.multiphase import SHAPES

    h = 4.5
    z = np.linspace(0.0, h, 20001)
    phi = SHAPES[shape](z, h)
    tail = np.concatenate([[0.0], np.cumsum(0.5 * (phi[1:] + phi[:-1]) * np.diff(z))])
    tail = tail[-1] - tail  # int_z^h phi
    i = np.arange(-5, 6)
    energy = sum(np.interp(np.sqrt(i**2 + (k + l + 1.0) ** 2), z, tail, right=0.0).sum()
                 for k in range(5) for l in range(5))
    assert abs(energy / ((2 / 3) * shape_moment(shape, 3, h)) - 1) < 0.03
