"""Nonlocal diffusion with Dirichlet and Neumann volume constraints against analytic solutions
(seed: Du, Lehoucq and Tartakovsky 2015), convergence in h, and bad input."""

import numpy as np
import pytest

from warpsph.nonlocal_diffusion import solve
from warpsph.params import ParameterError, resolve
from warpsph.scenarios.nonlocal_diffusion import PARAMS, build, error


def l2(**kw):
    return error(resolve(PARAMS, kw), "cpu")["l2_error"]


# (case, geometry, bound): measured at 20 across, h/dx = 1.5, quintic: 4.0e-3, 3.8e-3, 8.5e-4,
# 9.6e-5, 2.4e-5, 8.3e-3, 7.8e-3; the bounds are 1.5x those, so a wrong boundary treatment
# (Neumann ghosts without the mirror: 6.5e-2 on the square) or operator fails
CASES = [("dirichlet", "strip", 6e-3), ("neumann", "strip", 6e-3), ("mixed", "strip", 1.3e-3),
         ("variable_k", "strip", 1.5e-4), ("flux", "strip", 4e-5), ("dirichlet", "square", 1.25e-2),
         ("neumann", "square", 1.2e-2)]


@pytest.mark.parametrize("case, geometry, bound", CASES)
def test_analytic_cases(case, geometry, bound):
    e = l2(case=case, geometry=geometry, n_across=20)
    print(f"\n{case} on the {geometry}, 20 across: relative L2 error {e:.3e}")
    assert e < bound


@pytest.mark.parametrize("case", ["dirichlet", "neumann"])
def test_square_converges_at_second_order_in_h(case):
    # fixed Delta/h = 2/3: the seed's integral error C1 h^2 (measured orders: Dirichlet 2.10, 2.14;
    # Neumann with mirror ghosts 2.05, 2.10)
    n = np.array([10, 20, 40])
    e = np.array([l2(case=case, geometry="square", n_across=int(k)) for k in n])  # a parameter takes a Python int
    order = -np.polyfit(np.log(n), np.log(e), 1)[0]
    print(f"\n{case} square: errors {e}, order {order:.2f}")
    assert 1.8 <= order <= 2.2


def test_dirichlet_in_3d_cube():
    e = l2(case="dirichlet", geometry="cube", n_across=10)
    assert e < 0.075  # 10 across (5.1e-2 measured; 2D at 10 across: 3.5e-2)


def test_layer_thinner_than_support_is_rejected():
    with pytest.raises(ParameterError, match=r"boundary layer thickness .* is thinner than the kernel support"):
        l2(case="dirichlet", layer_factor=0.5)


def test_non_positive_k_is_rejected():
    with pytest.raises(ParameterError, match=r"parameter 'k' = 0.0 \[m\^2/s\] is not allowed: must be > 0"):
        l2(k=0.0)
    problem, _, _ = build(resolve(PARAMS, {}))
    problem.k[3] = -1.0
    with pytest.raises(ParameterError, match=r"diffusion coefficient k = -1 m\^2/s at particle 3; allowed: k > 0"):
        solve(problem, device="cpu", t_end=0.01)


def test_time_step_above_the_diffusive_limit_is_rejected():
    with pytest.raises(ParameterError, match=r"dt = 0.01 s is above the diffusive stability limit 0.0005\d* s"):
        l2(dt=0.01)
