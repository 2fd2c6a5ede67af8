"""Smoothing kernels: normalisation, lattice sums, odd gradient equal to the derivative of W."""

import numpy as np
import pytest
import warp as wp

from warpsph.kernels.smoothing import KERNELS

NAMES = sorted(KERNELS)


def evaluate(name, q_values, device):
    """(f(q), df/dq(q)) from the Warp functions themselves."""
    k = KERNELS[name]

    @wp.kernel(module="unique")
    def eval_shape(q: wp.array(dtype=float), f: wp.array(dtype=float), df: wp.array(dtype=float)):
        i = wp.tid()
        f[i] = wp.static(k.shape)(q[i])
        df[i] = wp.static(k.shape_dq)(q[i])

    q = wp.array(np.asarray(q_values, dtype=np.float32), dtype=float, device=device)
    f = wp.zeros_like(q)
    df = wp.zeros_like(q)
    wp.launch(eval_shape, dim=len(q_values), inputs=[q, f, df], device=device)
    return f.numpy().astype(np.float64), df.numpy().astype(np.float64)


def W(name, r, h, dim, device):
    k = KERNELS[name]
    f, _ = evaluate(name, np.asarray(r) / k.support(h), device)
    return k.norm(dim, h) * f


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("dim", [2, 3])
def test_kernel_integrates_to_one(name, dim, device):
    # Gauss-Legendre on each piece between the quintic's knots (q = 1/3, 2/3): exact to
    # round-off for these polynomials, so the 1e-6 bound tests the normalisation constants.
    h = 1.0
    rc = KERNELS[name].support(h)
    nodes, weights = np.polynomial.legendre.leggauss(16)
    r, w = [], []
    for a, b in [(0, 1 / 3), (1 / 3, 2 / 3), (2 / 3, 1)]:
        r.append(rc * (a + (b - a) * (nodes + 1) / 2))
        w.append(rc * (b - a) / 2 * weights)
    r, w = np.concatenate(r), np.concatenate(w)
    shell = 2 * np.pi * r if dim == 2 else 4 * np.pi * r**2
    assert abs(np.sum(w * shell * W(name, r, h, dim, device)) - 1.0) < 1e-6


def lattice_sum(name, h_over_dx, dim, device):
    """sum_j W(r_j) dx^d over a cubic lattice with one point at the origin."""
    dx = 1.0
    k = int(np.ceil(KERNELS[name].support(h_over_dx) / dx)) + 1
    g = np.arange(-k, k + 1) * dx
    pts = np.array(np.meshgrid(*[g] * dim, indexing="ij")).reshape(dim, -1).T
    return float(np.sum(W(name, np.linalg.norm(pts, axis=1), h_over_dx * dx, dim, device)) * dx**dim)


def test_lattice_sum_approaches_one(device):
    ratios = [1.0, 1.3, 1.5, 2.0, 3.0]
    print("\nlattice sum - 1 of sum_j W_ij dx^d")
    print("kernel        dim " + " ".join(f"h/dx={r:<5}" for r in ratios))
    for name in NAMES:
        for dim in (2, 3):
            errors = [lattice_sum(name, r, dim, device) - 1.0 for r in ratios]
            print(f"{name:<13} {dim:>3} " + " ".join(f"{e:+.3e} " for e in errors))
            if name == "wendland_c2":
                # the bounds: 1.5% at h/dx = 1.3, 0.2% at h/dx = 2; and falling with h/dx
                assert abs(errors[1]) < 0.015 and abs(errors[3]) < 0.002
                assert all(abs(a) > abs(b) for a, b in zip(errors, errors[1:]))
            else:
                # the quintic spline is within 2e-4 from h/dx = 1 (Morris 1997)
                assert max(abs(e) for e in errors) < 2e-4


@pytest.mark.parametrize("name", NAMES)
def test_gradient_is_odd_and_the_derivative_of_w(name, device):
    q = np.linspace(0.01, 0.99, 197)
    f, df = evaluate(name, q, device)
    step = 1e-3
    fp, _ = evaluate(name, q + step, device)
    fm, _ = evaluate(name, q - step, device)
    fd = (fp - fm) / (2 * step)
    # central difference of float32 values: truncation O(step^2 f''') ~ 1e-5, round-off
    # ~ 1e-7 / step ~ 1e-4 of max |f'|
    assert np.max(np.abs(fd - df)) < 1e-3 * np.max(np.abs(df))
    assert np.all(df <= 0) and abs(evaluate(name, [0.0], device)[1][0]) < 1e-12
    # grad W(r) = W'(|r|) r/|r| is odd: W' depends on |r| only, and the unit vector flips sign
    r = np.array([0.3, -0.2, 0.1])
    g_plus = df[50] * r / np.linalg.norm(r)
    g_minus = df[50] * (-r) / np.linalg.norm(-r)
    assert np.array_equal(g_plus, -g_minus)
    assert evaluate(name, [1.0, 1.2], device)[0].tolist() == [0.0, 0.0]
