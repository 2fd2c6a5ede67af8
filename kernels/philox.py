"""Philox4x32-10 counter-based random numbers (Salmon et al. 2011, Random123) as Warp functions.

output = philox(counter, key): no state in memory, the same bits on every device. warpsph keys
the noise of pair (i, j) at step k by the run seed and counts it by
(min(id_i, id_j), max(id_i, id_j), k, stream), so both particles of a pair draw the same
numbers, whatever the particle order, device or number of ranks.
"""

import warp as wp

vec4u = wp.types.vector(length=4, dtype=wp.uint32)
vec2u = wp.types.vector(length=2, dtype=wp.uint32)
RoundKeys = wp.types.vector(length=20, dtype=wp.uint32)  # the ten round keys of a key, two words each

PHILOX_M0 = wp.constant(wp.uint64(0xD2511F53))
PHILOX_M1 = wp.constant(wp.uint64(0xCD9E8D57))
GOLDEN, SQRT3_1 = 0x9E3779B9, 0xBB67AE85  # the Weyl increments of the key: golden ratio, sqrt(3) - 1
PHILOX_W0 = wp.constant(wp.uint32(GOLDEN))
PHILOX_W1 = wp.constant(wp.uint32(SQRT3_1))
LOW32 = wp.constant(wp.uint64(0xFFFFFFFF))


@wp.func
def philox_round(c: vec4u, k: vec2u) -> vec4u:
    """One Philox4x32 round: two 32 x 32 -> 64-bit products, xor with the key."""
    p0 = PHILOX_M0 * wp.uint64(c[0])
    p1 = PHILOX_M1 * wp.uint64(c[2])
    hi0 = wp.uint32(p0 >> wp.uint64(32))
    lo0 = wp.uint32(p0 & LOW32)
    hi1 = wp.uint32(p1 >> wp.uint64(32))
    lo1 = wp.uint32(p1 & LOW32)
    return vec4u(hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0)


@wp.func
def round_keys(key: vec2u) -> RoundKeys:
    """Philox's key schedule: round r's key is key + r (W0, W1), r = 0 ... 9."""
    keys = RoundKeys()
    k = key
    for r in range(10):
        keys[2 * r] = k[0]
        keys[2 * r + 1] = k[1]
        k = vec2u(k[0] + PHILOX_W0, k[1] + PHILOX_W1)
    return keys


@wp.func
def philox_rounds(counter: vec4u, keys: RoundKeys) -> vec4u:
    """Philox4x32-10 of ``counter`` under the round keys of its key (``round_keys``)."""
    c = counter
    for r in range(10):
        c = philox_round(c, vec2u(keys[2 * r], keys[2 * r + 1]))
    return c


@wp.func
def philox4x32_10(counter: vec4u, key: vec2u) -> vec4u:
    """Philox4x32 with 10 rounds: four uniformly distributed 32-bit words."""
    return philox_rounds(counter, round_keys(key))


@wp.func
def uniform_open(u: wp.uint32) -> float:
    """A 32-bit word to a float32 uniform on (0, 1): the top 24 bits, centred in their bin."""
    return float(u >> wp.uint32(8)) * 5.9604644775390625e-08 + 2.98023223876953125e-08


@wp.func
def unit_uniform4(bits: vec4u) -> wp.vec4:
    """Four independent uniforms on (-sqrt 3, sqrt 3): zero mean, unit variance, third moment 0."""
    return 1.7320508075688772 * (2.0 * wp.vec4(uniform_open(bits[0]), uniform_open(bits[1]), uniform_open(bits[2]),
                                               uniform_open(bits[3])) - wp.vec4(1.0))


@wp.func
def pair_noise(id_i: int, id_j: int, step: int, stream: int, keys: RoundKeys) -> wp.vec4:
    """Four zero-mean unit-variance random numbers shared by the pair (i, j) at ``step``: the same
    for (j, i). Uniform, not gaussian (as in DPD, Groot and Warren 1997): fluctuation-dissipation
    needs only the variance, the weak error of the time step is the same once the third moment
    vanishes, and a particle's velocity, the sum of many pair kicks, is gaussian (tested); the
    logarithms, roots and sines of Box-Muller cost as much as the rest of the pair."""
    lo = wp.min(id_i, id_j)
    hi = wp.max(id_i, id_j)
    return unit_uniform4(philox_rounds(vec4u(wp.uint32(lo), wp.uint32(hi), wp.uint32(step), wp.uint32(stream)), keys))


def seed_key(seed: int) -> vec2u:
    """The Philox key of a 64-bit run seed."""
    seed = int(seed) & 0xFFFFFFFFFFFFFFFF
    return vec2u(seed & 0xFFFFFFFF, seed >> 32)


def seed_round_keys(seed: int) -> RoundKeys:
    """The round keys of a run seed's key (``round_keys`` on the host): a pass whose key is the same
    for every particle reads them from its constants, where each pair would add them up again."""
    k0, k1 = (int(word) for word in seed_key(seed))
    words = []
    for r in range(10):
        words += [(k0 + r * GOLDEN) & 0xFFFFFFFF, (k1 + r * SQRT3_1) & 0xFFFFFFFF]
    return RoundKeys(*words)
