"""Smoothing kernels: normalisation, lattice sums, odd gradient equal to the derivative of W; the
pair loops' divisions, roots, cos and exp."""

import numpy as np
import pytest
import warp as wp

from warpsph.kernels.arithmetic import cosine, divide, exponential, root
from warpsph.kernels.smoothing import KERNELS, kernel_gradient, kernel_value

NAMES = sorted(KERNELS)


def evaluate(name, q_values, device):
    """(f(q), df/dq(q)) from the Warp functions themselves."""
    k = KERNELS[name]

    @wp.kernel(module="unique")
    def eval_shape(q: wp.array(dtype=float), f: wp.array(dtype=float), df: wp.array(dtype=float)):
        i = wp.tid()
        shape = wp.static(k.shape)(q[i])
        f[i] = shape[0]
        df[i] = shape[1]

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
def test_shape_derivative_is_the_derivative_of_the_shape(name, device):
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
    assert evaluate(name, [1.0, 1.2], device)[0].tolist() == [0.0, 0.0]


def gradients(name, r_ij, device):
    """(W(|r|), grad W(r)) from the solver's own kernel_value and kernel_gradient (h = 1, 3D)."""
    k = KERNELS[name].constants(3, 1.0)

    @wp.kernel(module="unique")
    def eval_gradient(k: KERNELS[name].Constants, r_ij: wp.array(dtype=wp.vec3), w: wp.array(dtype=float),
                      g: wp.array(dtype=wp.vec3)):
        i = wp.tid()
        r = wp.length(r_ij[i])
        w[i] = kernel_value(r, k)
        g[i] = kernel_gradient(r_ij[i], r, k)

    r = wp.array(np.asarray(r_ij, dtype=np.float32), dtype=wp.vec3, device=device)
    w, g = wp.zeros(len(r_ij), dtype=float, device=device), wp.zeros(len(r_ij), dtype=wp.vec3, device=device)
    wp.launch(eval_gradient, dim=len(r_ij), inputs=[k, r, w, g], device=device)
    return w.numpy().astype(np.float64), g.numpy().astype(np.float64)


@pytest.mark.parametrize("name", NAMES)
def test_gradient_is_odd_and_the_gradient_of_w(name, device):
    # the solver's grad W_ij (kernel_gradient) at random r_ij inside the support: odd bit for bit
    # (grad W(-r) = -grad W(r), so that pair forces are antisymmetric), pointing along -r_ij, and
    # equal to the central difference of the solver's W (kernel_value) along each axis: step 1e-3
    # of the support, float32 W ~1e-7 relative, so round-off ~1e-4 of max |grad W|, truncation ~1e-6
    rc = KERNELS[name].support(1.0)
    rng = np.random.default_rng(3)
    r_ij = rng.normal(size=(64, 3))
    r_ij *= (rng.uniform(0.05, 0.95, 64) * rc / np.linalg.norm(r_ij, axis=1))[:, None]
    _, g = gradients(name, r_ij, device)
    _, g_minus = gradients(name, -r_ij, device)
    assert np.array_equal(g_minus, -g)
    unit = r_ij / np.linalg.norm(r_ij, axis=1)[:, None]
    assert np.all(np.einsum("ij,ij->i", g, unit) < 0)
    assert np.allclose(np.linalg.norm(np.cross(g, unit), axis=1), 0.0, atol=1e-6 * np.abs(g).max())
    step = 1e-3 * rc
    fd = np.stack([(gradients(name, r_ij + step * e, device)[0] - gradients(name, r_ij - step * e, device)[0])
                   / (2 * step) for e in np.eye(3)], axis=1)
    assert np.max(np.abs(fd - g)) < 1e-3 * np.max(np.abs(g))
    w_out, g_out = gradients(name, unit * 1.01 * rc, device)
    assert np.all(w_out == 0.0) and np.all(g_out == 0.0)  # nothing beyond the support


@wp.kernel
def pair_arithmetic(a: wp.array(dtype=float), b: wp.array(dtype=float), q: wp.array(dtype=float),
                    r: wp.array(dtype=float), c: wp.array(dtype=float), e: wp.array(dtype=float)):
    i = wp.tid()
    q[i] = divide(a[i], b[i])
    r[i] = root(a[i])
    x = 4.72 * float(i) / float(q.shape[0])  # the cosine shape's arguments, 0 .. 3 pi / 2
    c[i] = cosine(x)
    e[i] = exponential(-0.95 * x)  # the gaussian shape's, 0 .. -4.5


def test_pair_arithmetic_on_each_device(device):
    """kernels.arithmetic: quotients and roots correctly rounded on the CPU, within 2 ulp on a GPU,
    over the magnitudes of SI pair terms (quotients 1e-30 .. 1e30), and sqrt(0) = 0; cos and exp
    over the shape functions' arguments within 2e-6 (absolute) and 1e-6 (relative)."""
    rng = np.random.default_rng(5)
    a = np.concatenate([[0.0], 10.0 ** rng.uniform(-15, 15, 4095)]).astype(np.float32)
    b = (10.0 ** rng.uniform(-15, 15, 4096)).astype(np.float32)
    arrays = [wp.array(v, dtype=float, device=device) for v in (a, b) + (np.zeros_like(a),) * 4]
    wp.launch(pair_arithmetic, dim=len(a), inputs=arrays, device=device)
    q, r, c, e = (v.numpy() for v in arrays[2:])
    exact_q, exact_r = np.float32(a / b), np.sqrt(a)
    ulps = 0 if device == "cpu" else 2
    assert np.all(np.abs(q - exact_q) <= ulps * np.spacing(exact_q))
    assert np.all(np.abs(r - exact_r) <= ulps * np.spacing(exact_r)) and r[0] == 0.0
    x = 4.72 * np.arange(len(a)) / len(a)
    assert np.abs(c - np.cos(x)).max() < 2e-6  # CUDA's __cosf: 4e-7 within pi, more beyond
    assert np.abs(e / np.exp(-0.95 * x) - 1.0).max() < 1e-6  # __expf: 2 + 1.2 |x| ulp
