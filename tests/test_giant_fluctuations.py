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


def test_the_correlation_time_is_the_integral_of_the_squared_autocorrelation():
    # tau_2 = integral rho(t)^2 dt from the drift's eigenmodes, against the same integral by
    # quadrature of rho(t) = u.expm(A t) P u / u.P u on a few cells (the same drift and covariance)
    from scipy.linalg import expm, solve_continuous_lyapunov

    cells, q = 8, 3.0 / WIDTH
    s, tau = confined_spectrum(q, **FLUID, cells=cells, correlation=True)
    n, h = cells - 1, WIDTH / cells
    second = (np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1) - 2 * np.eye(n)) / h ** 2
    fourth = second @ second
    fourth[0, 0] += 2 / h ** 4
    fourth[-1, -1] += 2 / h ** 4
    a = q * q * np.eye(n) - second
    b = fourth - 2 * q * q * second + q ** 4 * np.eye(n)
    drift = np.block([[-NU * np.linalg.inv(a) @ b, np.zeros((n, n))], [-GRADIENT * np.eye(n), -D * a]])
    noise = np.zeros((2 * n, 2 * n))
    noise[:n, :n] = 2 * KT * q * q / RHO * NU * np.linalg.inv(a) @ b @ np.linalg.inv(a) / h
    p = solve_continuous_lyapunov(drift, -noise)
    u = np.concatenate([np.zeros(n), np.full(n, h / WIDTH)])
    assert WIDTH * u @ p @ u == pytest.approx(s[0], rel=1e-12)
    times = np.linspace(0.0, 40 * tau[0], 4001)
    step = expm(drift * (times[1] - times[0]))
    rho, x = [], p @ u
    for _ in times:
        rho.append(u @ x / (u @ p @ u))
        x = step @ x
    assert np.trapezoid(np.array(rho) ** 2, times) == pytest.approx(tau[0], rel=1e-3)


@pytest.mark.slow
def test_gravity_rolls_the_spectrum_off_at_lambda(tmp_path):
    # the study's gravity case as a CPU stand-in: one run of 16 across at Lambda L = 10 over 3 gap
    # times; the roll-off of the confined theory that fits its spectrum best, against Lambda L
    # within 3 of its standard errors (the run's own, from the theory's correlation times)
    import h5py

    from warpsph.cli import main
    from warpsph.params import resolve
    from warpsph.scenarios import get_scenario
    from warpsph.studies.giant_fluctuations import fits_with_gravity, spectrum_row

    over = {"lambda_l": 10.0, "gap_times": 3.0, "modes": 10}
    assert main(["run", "giant_fluctuations", "--out", str(tmp_path), "--device", "cpu", "--quiet"]
                + [a for k, v in over.items() for a in ("--set", f"{k}={v}")]) == 0
    scene = get_scenario("giant_fluctuations")
    p = resolve(scene.params, over)
    with h5py.File(tmp_path / "giant_fluctuations.h5") as f:
        row = fits_with_gravity(spectrum_row(p, [scene.analyse(p, f)]))
    # the fit's minimum inside its grid, and its error under 15% of Lambda L: a test that can tell a wrong roll-off
    assert not row["at_edge"] and row["rolloff_fit_l_error"] < 1.5
    assert abs(row["rolloff_fit_l"] - 10.0) < 3 * row["rolloff_fit_l_error"]
