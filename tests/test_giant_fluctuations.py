"""The theory of giant fluctuations (warpsph.giant_fluctuations): the confined spectrum between
free-slip walls against its exact sine series, and its approach to the bulk spectrum at q L >> 1,
with and without gravity."""

import numpy as np
import pytest

from warpsph.giant_fluctuations import bulk_spectrum, confined_spectrum, rolloff, s_inf

WIDTH, KT, RHO, NU, D = 1e-3, 4e-21, 1e3, 1e-6, 1e-7
GRADIENT = -0.6 / WIDTH
FLUID = {"width": WIDTH, "kT": KT, "gradient": GRADIENT, "rho": RHO, "nu": NU, "diffusivity": D}


@pytest.mark.parametrize("ql", [1.0, 6.0, 30.0])
def test_free_slip_walls_give_the_sine_series(ql):
    # between free-slip walls held at fixed concentration the sine modes sin(n pi y / L) are the
    # eigenmodes: S(q) = S_inf sum over odd n of 8 / (n pi)^2 q^2 / k_n^6, k_n^2 = q^2 + (n pi / L)^2;
    # the grid's error is second order, 2e-4 at 128 cells
    q = ql / WIDTH
    n = np.arange(1, 20001, 2)
    k2 = q * q + (n * np.pi / WIDTH) ** 2
    series = s_inf(KT, GRADIENT, RHO, NU, D) * np.sum(8 / (n * np.pi) ** 2 * q * q / k2 ** 3)
    assert confined_spectrum(q, **FLUID, cells=128, slip=True)[0] == pytest.approx(series, rel=3e-4)


def test_no_slip_walls_tend_to_the_bulk_as_one_minus_a_boundary_layer():
    # S / S_bulk = 1 - alpha / (q L) at q L >> 1 (the held walls' layers, about 1 / q thick); with
    # gravity the same against S_inf / (q^4 + Lambda^4)
    si = s_inf(KT, GRADIENT, RHO, NU, D)
    q = np.array([60.0, 120.0]) / WIDTH
    ratio = confined_spectrum(q, **FLUID, cells=256) / bulk_spectrum(q, si)
    alpha = (1 - ratio) * q * WIDTH
    assert 3.5 < alpha[0] < 5.0 and alpha[1] == pytest.approx(alpha[0], rel=0.1)
    g_beta = (10 / WIDTH) ** 4 * NU * D / abs(GRADIENT)  # Lambda L = 10
    lam = rolloff(1.0, g_beta, GRADIENT, NU, D)
    assert lam * WIDTH == pytest.approx(10.0)
    gravity = confined_spectrum(q, **FLUID, g_beta=g_beta, cells=256) / bulk_spectrum(q, si, lam)
    assert np.allclose(gravity, ratio, rtol=0.02)
    low = confined_spectrum(np.array([3.0]) / WIDTH, **FLUID, g_beta=g_beta, cells=128)
    assert low[0] < 0.05 * bulk_spectrum(3.0 / WIDTH, si)  # gravity's roll-off below Lambda
