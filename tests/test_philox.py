"""Philox4x32-10 reproduces the Random123 known-answer vectors; its uniforms and the unit-variance
pair noise pass mean, variance, lag-1 correlation and fourth-moment checks over 1e6 draws."""

import numpy as np
import warp as wp

from warpsph.kernels.philox import philox4x32_10, uniform_open, unit_uniform4, vec2u, vec4u

KAT = [  # Random123 kat_vectors: counter, key -> output
    ((0, 0, 0, 0), (0, 0), (0x6627E8D5, 0xE169C58D, 0xBC57AC4C, 0x9B00DBD8)),
    ((0xFFFFFFFF,) * 4, (0xFFFFFFFF,) * 2, (0x408F276D, 0x41C83B0E, 0xA20BC7C6, 0x6D5451FD)),
    ((0x243F6A88, 0x85A308D3, 0x13198A2E, 0x03707344), (0xA4093822, 0x299F31D0),
     (0xD16CFE09, 0x94FDCCEB, 0x5001E420, 0x24126EA1)),
]


@wp.kernel
def philox_words(counter: wp.array(dtype=vec4u), key: wp.array(dtype=vec2u), out: wp.array(dtype=vec4u)):
    i = wp.tid()
    out[i] = philox4x32_10(counter[i], key[i])


@wp.kernel
def draws(key: vec2u, uniforms: wp.array(dtype=float), normals: wp.array(dtype=float)):
    i = wp.tid()
    bits = philox4x32_10(vec4u(wp.uint32(i), wp.uint32(0), wp.uint32(7), wp.uint32(0)), key)
    z = unit_uniform4(bits)
    for c in range(4):
        uniforms[4 * i + c] = uniform_open(bits[c])
        normals[4 * i + c] = z[c]


def test_known_answer_vectors(device):
    counter = wp.array(np.array([c for c, _, _ in KAT], dtype=np.uint32), dtype=vec4u, device=device)
    key = wp.array(np.array([k for _, k, _ in KAT], dtype=np.uint32), dtype=vec2u, device=device)
    out = wp.zeros(len(KAT), dtype=vec4u, device=device)
    wp.launch(philox_words, dim=len(KAT), inputs=[counter, key, out], device=device)
    assert out.numpy().tolist() == [list(o) for _, _, o in KAT]


def test_uniform_and_noise_statistics(device):
    n = 1_000_000
    u = wp.zeros(n, dtype=float, device=device)
    z = wp.zeros(n, dtype=float, device=device)
    wp.launch(draws, dim=n // 4, inputs=[vec2u(12345, 678), u, z], device=device)
    u, z = u.numpy().astype(np.float64), z.numpy().astype(np.float64)
    assert u.min() > 0.0 and u.max() < 1.0
    # tolerances: 5 standard errors of each estimator over n draws
    se = 1 / np.sqrt(n)
    assert abs(u.mean() - 0.5) < 5 * np.sqrt(1 / 12) * se
    assert abs(u.var() - 1 / 12) < 5 * np.sqrt(1 / 180) * se  # Var(u^2-ish): sqrt(E[(u-1/2)^4] - 1/144)
    assert abs(np.corrcoef(u[:-1], u[1:])[0, 1]) < 5 * se
    assert abs(z.mean()) < 5 * se
    assert abs(z.var() - 1.0) < 5 * np.sqrt(2.0) * se
    assert abs(np.corrcoef(z[:-1], z[1:])[0, 1]) < 5 * se
    assert abs(np.mean(z**3)) < 5 * np.sqrt(27 / 7) * se  # E z^6 = 27/7: no skew
    assert abs(np.mean(z**4) - 1.8) < 5 * np.sqrt(9.0 - 1.8**2) * se  # uniform on (-sqrt 3, sqrt 3)
