"""Philox4x32-10 reproduces the Random123 known-answer vectors; its uniforms and the unit-variance
pair noise pass mean, variance, lag-1 correlation and fourth-moment checks over 1e6 draws; the pair
noise the solver draws is shared by a pair and independent between pairs, streams and steps."""

import numpy as np
import warp as wp

from warpsph.kernels.philox import (RoundKeys, pair_noise, philox4x32_10, round_keys, seed_key, seed_round_keys,
                                    uniform_open, unit_uniform4, vec2u, vec4u)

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


@wp.kernel
def schedule(key: wp.array(dtype=vec2u), out: wp.array(dtype=RoundKeys)):
    i = wp.tid()
    out[i] = round_keys(key[i])


def test_the_hosts_round_keys_are_the_devices(device):
    # a pass with one key for every particle reads its round keys from the constants, made on the
    # host (seed_round_keys); a batched ensemble's pass makes each member's on the device
    seeds = [0, 1, 2024, 2**32 - 1, 2**32 + 5, 2**64 - 1]
    keys = wp.array(np.array([tuple(seed_key(s)) for s in seeds], dtype=np.uint32), dtype=vec2u, device=device)
    out = wp.zeros(len(seeds), dtype=RoundKeys, device=device)
    wp.launch(schedule, dim=len(seeds), inputs=[keys, out], device=device)
    assert out.numpy().tolist() == [list(seed_round_keys(s)) for s in seeds]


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


def pair_noise_samples(device, n=200_000, step=7):
    """pair_noise(i, j, step, 0, key) for n triples of ids (a, b, c): the pairs (a, b), (b, a), (a, c)."""

    @wp.kernel(module="unique")
    def sample(key: vec2u, step: int, ab: wp.array(dtype=wp.vec4), ba: wp.array(dtype=wp.vec4),
               ac: wp.array(dtype=wp.vec4)):
        k = wp.tid()
        a = 3 * k + 1
        keys = round_keys(key)
        ab[k] = pair_noise(a, a + 1, step, 0, keys)
        ba[k] = pair_noise(a + 1, a, step, 0, keys)
        ac[k] = pair_noise(a, a + 2, step, 0, keys)

    out = [wp.zeros(n, dtype=wp.vec4, device=device) for _ in range(3)]
    wp.launch(sample, dim=n, inputs=[vec2u(2024, 7), step, *out], device=device)
    return [o.numpy().astype(np.float64) for o in out]


def test_pair_noise_is_shared_by_a_pair_and_independent_between_pairs_and_streams(device):
    # what the random stress and the random flux draw (kernels.philox.pair_noise): the same four
    # numbers for (i, j) and (j, i), so that a pair's random forces are antisymmetric; zero mean,
    # unit variance; and uncorrelated between pairs that share a particle, (1, 2) and (1, 3), and
    # between the momentum (xyz) and solute (w) streams of one pair. Tolerances: 5 standard errors
    # of a correlation or mean over n = 2e5 samples, 5 / sqrt(n) = 0.011; of a variance (uniform
    # fourth moment 9/5), 5 sqrt(0.8 / n) = 0.010
    ab, ba, ac = pair_noise_samples(device)
    n = len(ab)
    assert np.array_equal(ab, ba)
    se = 1 / np.sqrt(n)
    assert np.all(np.abs(ab.mean(axis=0)) < 5 * se)
    assert np.all(np.abs(ab.var(axis=0) - 1.0) < 5 * np.sqrt(0.8 / n))
    cross_pairs = np.array([np.corrcoef(ab[:, c], ac[:, c])[0, 1] for c in range(4)])
    assert np.all(np.abs(cross_pairs) < 5 * se), cross_pairs
    streams = np.corrcoef(ab.T)  # 4 x 4: xyz momentum and w solute of one pair
    assert np.all(np.abs(streams[~np.eye(4, dtype=bool)]) < 5 * se), streams
    later = pair_noise_samples(device, step=8)[0]  # the next step draws anew
    assert np.all(np.abs([np.corrcoef(ab[:, c], later[:, c])[0, 1] for c in range(4)]) < 5 * se)
