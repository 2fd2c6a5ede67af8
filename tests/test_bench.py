"""The benchmark's box made on the device is the box scenario's lattice, bit for bit, with
velocities of the box's rms; a variant timed on it runs as on the host's box; the memory a state
holds counts its record of x, n, v and P once, a view into it keeps it alive, and a pass reads a
neighbour's four out of it."""

import gc
import weakref

import numpy as np
import pytest
import warp as wp

from warpsph.bench import box_on_device, held_bytes, time_warpsph
from warpsph.kernels.passes import NeighbourRecord, position_and_density, velocity_and_pressure
from warpsph.kernels.philox import seed_key
from warpsph.params import resolve
from warpsph.scenarios import get_scenario
from warpsph.state import State


@pytest.mark.parametrize("dim,side", [(2, 40), (3, 14)])
def test_the_box_made_on_the_device_is_the_lattice(dim, side, device):
    box = get_scenario("box")
    p = resolve(box.params, {"dim": dim, "n_side": side, "v_rms": 1e-3})
    host = box.setup(p).particles
    n = side ** dim
    x, v = wp.zeros(n, dtype=wp.vec3, device=device), wp.zeros(n, dtype=wp.vec3, device=device)
    pid = wp.zeros(n, dtype=wp.int32, device=device)
    wp.launch(box_on_device, dim=n, device=device, inputs=[wp.vec3i(*([side] * dim + [1] * (3 - dim))),
                                                           wp.float64(p["dx"]), 1e-3, seed_key(7), x, v, pid])
    assert np.array_equal(x.numpy(), host["x"].astype(np.float32))
    assert np.array_equal(pid.numpy(), np.arange(n))
    v = v.numpy().astype(np.float64)
    assert not v[:, dim:].any()
    # uniform draws: the variance of v^2 / v_rms^2 is 4/5, so the rms over n dim draws is within
    # 4 sqrt(4/5 / (n dim)) / 2 of 1 (four standard errors)
    rms = np.sqrt(np.mean(v[:, :dim] ** 2)) / 1e-3
    assert abs(rms - 1) < 2 * np.sqrt(0.8 / (n * dim))


def test_a_variant_times_the_box_made_on_the_device(device):
    options = {"reorder": True, "graph": True, "search": "cells"}
    made = {on: time_warpsph(3000, dim=3, device=wp.get_device(device), steps=2, options=options, scenario="box",
                             overrides={"density": "continuity"}, terms=(), on_device=on) for on in (False, True)}
    assert made[True]["particles"] == made[False]["particles"] == 14 ** 3
    assert made[True]["neighbours"] == made[False]["neighbours"] == 92
    assert made[True]["held_bytes_per_particle"] == made[False]["held_bytes_per_particle"]


def test_x_n_v_and_p_are_one_record_per_particle_and_held_once(device):
    box = get_scenario("box")
    fields = box.setup(resolve(box.params, {"dim": 3, "n_side": 4})).model.fields
    state = State.zeros(fields, 64, device)
    state.v.assign(np.tile([1.0, 2.0, 3.0], (64, 1)).astype(np.float32))
    state.p.fill_(5.0)
    near = state.near.numpy()
    assert np.array_equal(near["v"], state.v.numpy()) and (near["p"] == 5.0).all() and not near["x"].any()
    element = {wp.vec3: 12, float: 4, wp.int32: 4}
    assert held_bytes(state.storage) == 64 * sum(element[f.dtype] for f in fields)
    records = weakref.ref(state.near)
    x = state.x
    del state, near
    gc.collect()
    assert records() is not None  # a view that outlives its state keeps the records
    del x
    gc.collect()
    assert records() is None


@wp.kernel
def read_records(near: wp.array(dtype=NeighbourRecord), order: wp.array(dtype=wp.int32), xn: wp.array(dtype=wp.vec4),
                 vp: wp.array(dtype=wp.vec4)):
    i = wp.tid()
    xn[i] = position_and_density(near, order[i])
    vp[i] = velocity_and_pressure(near, order[i])


def test_a_pass_reads_the_record_of_a_neighbour_as_the_fields_hold_it(device):
    box = get_scenario("box")
    state = State.zeros(box.setup(resolve(box.params, {"dim": 3, "n_side": 4})).model.fields, 64, device)
    rng = np.random.default_rng(1)
    x, v, n, p = (rng.normal(size=shape).astype(np.float32) for shape in ((64, 3), (64, 3), 64, 64))
    for name, value in (("x", x), ("v", v), ("n", n), ("p", p)):
        getattr(state, name).assign(value)
    order = rng.permutation(64).astype(np.int32)  # neighbours in no particular order
    xn, vp = (wp.zeros(64, dtype=wp.vec4, device=device) for _ in range(2))
    wp.launch(read_records, dim=64, inputs=[state.near, wp.array(order, device=device), xn, vp], device=device)
    assert np.array_equal(xn.numpy(), np.column_stack([x, n])[order])
    assert np.array_equal(vp.numpy(), np.column_stack([v, p])[order])
