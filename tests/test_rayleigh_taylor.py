"""Rayleigh-Taylor growth: the reference, the viscous interface determinant (Chandrasekhar 1961), and
the scene's refusals. The growth itself at 32 per wavelength is the scene's default run
(tests/test_defaults.py: nu = 1e-3, within 10% of 12.659 1/s; measured +0.95%, where the slip
approximation (A g k + nu^2 k^4)^(1/2) - nu k^2 would be +11%)."""

import math

import pytest

from warpsph.analytic import rayleigh_taylor_rate
from warpsph.params import ParameterError, resolve
from warpsph.scenarios import get_scenario

ATWOOD_HALF = {"rho_lower": 1.0, "rho_upper": 3.0, "g": 9.81}


@pytest.mark.parametrize("nu, wavelength, rate", [(1e-4, 0.1, 16.320), (1e-3, 0.1, 12.659), (1e-2, 0.1, 3.652),
                                                  (1e-2, 0.05, 1.934)])
def test_the_viscous_growth_rate_is_the_published_root(nu, wavelength, rate):
    # ../shared/REFERENCES.md: the four roots of the 4 x 4 determinant, equal kinematic viscosities
    n = rayleigh_taylor_rate(2 * math.pi / wavelength, nu_lower=nu, nu_upper=nu, **ATWOOD_HALF)
    assert n == pytest.approx(rate, abs=6e-4)


def test_the_growth_rate_tends_to_the_inviscid_one_and_tension_stops_it_beyond_k_c():
    k, sigma = 2 * math.pi / 0.1, 1e-3  # k_c = (Delta rho g / sigma)^(1/2) = 140 1/m
    for nu in (1e-9, 1e-10):  # the viscous correction goes as nu^(1/2): 0.2% at 1e-7
        n = rayleigh_taylor_rate(k, nu_lower=nu, nu_upper=nu, sigma=sigma, **ATWOOD_HALF)
        assert n == pytest.approx(math.sqrt((0.5 * 9.81 * k) - sigma * k ** 3 / 4), rel=1e-3)
    k_c = math.sqrt(2 * 9.81 / sigma)
    assert rayleigh_taylor_rate(1.25 * k_c, nu_lower=1e-3, nu_upper=1e-3, sigma=sigma, **ATWOOD_HALF) == 0.0
    assert 0 < rayleigh_taylor_rate(0.8 * k_c, nu_lower=1e-3, nu_upper=1e-3, sigma=sigma, **ATWOOD_HALF) < \
        rayleigh_taylor_rate(0.5 * k_c, nu_lower=1e-3, nu_upper=1e-3, sigma=sigma, **ATWOOD_HALF)


@pytest.mark.parametrize("overrides, message", [
    ({"ka0": 0.2}, r"parameter 'ka0' = 0.2 is not allowed: the start must be in the linear phase"),
    ({"depth": 0.5}, r"parameter 'depth' = 0.5 is not allowed: each layer at least a wavelength deep"),
    ({"density_ratio": 0.5}, r"parameter 'density_ratio' = 0.5 is not allowed: the upper fluid must be the heavier"),
    ({"nu": -1e-3}, r"parameter 'nu' = -0.001 \[m\^2/s\] is not allowed: must be > 0"),
    ({"viscosity_ratio": 0.0}, r"parameter 'viscosity_ratio' = 0.0 is not allowed: must be > 0 and <= 10000"),
])
def test_bad_rayleigh_taylor_input_is_named_before_any_work(overrides, message):
    sc = get_scenario("rayleigh_taylor")
    with pytest.raises(ParameterError, match=message):
        sc.setup(resolve(sc.params, overrides))
