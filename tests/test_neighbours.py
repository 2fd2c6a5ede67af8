"""Verlet lists from the sorted cells equal a brute-force O(N^2) search, with and without periodic
axes, in the order of a HashGrid query; the Verlet list is rebuilt when, and only when, a
particle has moved past the trigger; the list-free pass over sorted cells gives the numbers of
the lists bit for bit."""

import numpy as np
import pytest
import warp as wp

from warpsph.kernels.geometry import PeriodicBox, minimum_image
from warpsph.neighbours import NeighbourGrid, VerletList, make_box
from warpsph.params import ParameterError, resolve
from warpsph.run import run, solver_for
from warpsph.scenarios import get_scenario
from warpsph.solver import Solver
from warpsph.state import State

MAX_NEIGHBOURS = 256


@wp.kernel
def hash_grid_neighbours(grid: wp.uint64, lo: wp.vec3, inv_width: wp.vec3, query: float,
                         x: wp.array(dtype=wp.vec3), box: PeriodicBox, radius: float, out: wp.array2d(dtype=wp.int32),
                         count: wp.array(dtype=wp.int32)):
    """Every j != i within radius of x_i in the order of a HashGrid query over the cells."""
    i = wp.tid()
    c = int(0)
    for j in wp.hash_grid_query(grid, wp.cw_mul(x[i] - lo, inv_width), query):
        if j != i and wp.length_sq(minimum_image(x[i] - x[j], box)) < radius * radius:
            if c < MAX_NEIGHBOURS:
                out[c, i] = j
            c += 1
    count[i] = c


def hash_grid_lists(grid: NeighbourGrid, x: wp.array, box: PeriodicBox) -> tuple:
    """(nbr, count) of a HashGrid query over the grid's cells, ``nbr`` column-major as the lists':
    the order of every sum over neighbours."""
    c = grid.cells
    q = (x.numpy() - np.array(c.lo, dtype=np.float32)) * np.array(c.inv_width, dtype=np.float32)  # float32 as cw_mul
    q = wp.array(q, dtype=wp.vec3, device=x.device)
    hash_grid = wp.HashGrid(*grid.dims, device=x.device)
    hash_grid.build(q, 1.0)
    out = wp.zeros((MAX_NEIGHBOURS, x.shape[0]), dtype=wp.int32, device=x.device)
    count = wp.zeros(x.shape[0], dtype=wp.int32, device=x.device)
    wp.launch(hash_grid_neighbours, dim=x.shape[0], device=x.device,
              inputs=[hash_grid.id, c.lo, c.inv_width, c.query, x, box, grid.radius, out, count])
    return out.numpy(), count.numpy()


def brute_force(x, lo, hi, periodic, radius):
    d = x[:, None, :] - x[None, :, :]
    period = np.where(periodic, np.asarray(hi) - np.asarray(lo), 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        shift = np.where(period > 0, np.round(d / np.where(period > 0, period, 1.0)), 0.0)
    r = np.linalg.norm(d - shift * period, axis=-1)
    np.fill_diagonal(r, np.inf)
    return [set(np.nonzero(row < radius)[0]) for row in r]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic", [(False, False, False), (True, False, True), (True, True, True)])
@pytest.mark.parametrize("length_x", [1.3, 0.48])  # 0.48: 2.09 radii, the fewest cells a query spans
def test_verlet_lists_match_brute_force(dim, periodic, length_x, device):
    rng = np.random.default_rng(7)
    lo, hi = (0.0, -0.5, 0.25), (length_x, 0.6, 1.0)  # unequal lengths, not multiples of the radius
    hi = hi if dim == 3 else (hi[0], hi[1], lo[2])
    n = 600 if dim == 2 else 1500
    x = rng.uniform(lo, hi, size=(n, 3)).astype(np.float32)
    # particles within a hair of the periodic faces, where minimum images matter
    x[:20, 0] = np.float32(lo[0]) + np.float32(1e-6)
    x[20:40, 0] = np.float32(hi[0]) - np.float32(1e-6)
    if dim == 2:
        x[:, 2] = lo[2]
    radius = 0.23
    per = tuple(p and a < dim for a, p in enumerate(periodic))
    grid = NeighbourGrid(lo=lo, hi=hi, periodic=per, radius=radius, count=n, dim=dim, device=device)
    xw = wp.array(x, dtype=wp.vec3, device=device)
    expected = brute_force(x.astype(np.float64), lo, hi, per, radius)
    if any(per):
        assert sum(len(e) for e in expected[:40]) > 0  # the face particles do have wrapped neighbours
    nl = VerletList(grid, make_box(lo, hi, per), n, capacity=4)  # too small: it must grow
    assert nl.build(xw, wp.zeros_like(xw))
    nbr, cnt = nl.nbr.numpy(), nl.count.numpy()
    hash_nbr, hash_cnt = hash_grid_lists(grid, xw, make_box(lo, hi, per))
    for i in range(n):
        found = nbr[:cnt[i], i].tolist()
        assert len(found) == len(set(found)), f"particle {i} listed a neighbour twice"
        assert set(found) == expected[i], f"particle {i}"
        assert found == hash_nbr[:hash_cnt[i], i].tolist(), f"particle {i}: not in the HashGrid query's order"
    # one list per cluster of 8: every neighbour of every member, once
    nl = VerletList(grid, make_box(lo, hi, per), n, cluster=8)
    nl.build(xw, wp.zeros_like(xw))
    nbr, cnt = nl.nbr.numpy(), nl.count.numpy()
    assert len(cnt) == -(-n // 8)
    for c in range(len(cnt)):
        found = nbr[:cnt[c], c].tolist()
        assert len(found) == len(set(found)), f"cluster {c} listed a neighbour twice"
        assert set(found) == set().union(*expected[8 * c:8 * c + 8]), f"cluster {c}"


def test_periodic_length_below_two_radii_is_rejected():
    with pytest.raises(ValueError, match="axis x .* at least 2 search radii"):
        NeighbourGrid(lo=(0, 0, 0), hi=(0.3, 1, 0), periodic=(True, False, False), radius=0.2, count=1, dim=2,
                      device="cpu")


def test_displacement_is_the_minimum_image(device):
    lo, hi, per = (0.0, 0.0, 0.0), (1.0, 1.0, 0.0), (True, True, False)
    grid = NeighbourGrid(lo=lo, hi=hi, periodic=per, radius=0.3, count=2, dim=2, device=device)
    nl = VerletList(grid, make_box(lo, hi, per), 2)
    built = wp.array([[0.01, 0.5, 0.0], [0.5, 0.5, 0.0]], dtype=wp.vec3, device=device)
    x = wp.array([[0.99, 0.5, 0.0], [0.5, 0.56, 0.0]], dtype=wp.vec3, device=device)  # 0.02 across the seam, 0.06
    assert not nl.moved(x, built, 0.03, 1)
    assert nl.moved(x, built, 0.03, 2)
    assert not nl.moved(built, built, 0.0, 2)  # the flag was cleared
    assert nl.moved(x, built, 0.01, 1)


@pytest.mark.parametrize("v_rms,rebuilt", [(0.0, False), (1e-3, True)])
def test_list_rebuilt_only_when_particles_moved(v_rms, rebuilt):
    solver, _, setup = solver_for("box", {"dim": 2, "n_side": 16, "v_rms": v_rms})
    dt = min(setup.model.dt_limits().values())
    solver.initialise(dt)
    solver.advance(dt, 0, 200)
    solver.check()  # no particle passed the drift's limit between checks
    assert (solver.builds > 1) == rebuilt  # the first build is the calibration's


def test_the_drifts_flags_make_the_checks_that_moved_beyond_makes():
    # the check of each step's start read from the drift of the step before (one call of 300 steps),
    # against moved_beyond at every check (a call per step, its look-ahead dropped): the same builds
    runs = []
    for look_ahead in (True, False):
        solver, _, setup = solver_for("box", {"dim": 2, "n_side": 16, "v_rms": 3e-3})
        dt = min(setup.model.dt_limits().values())
        solver.initialise(dt)
        if look_ahead:
            solver.advance(dt, 0, 300)
        else:
            for step in range(300):
                solver._ahead = None
                solver.advance(dt, step, 1)
        solver.check()
        runs.append((solver.builds, solver.state.x.numpy()[np.argsort(solver.state.pid.numpy())]))
    (builds, x), (builds_now, x_now) = runs
    assert builds > 3 and builds == builds_now
    assert np.array_equal(x, x_now)


@pytest.mark.parametrize("name,overrides", [("box", {"dim": 3, "n_side": 10, "v_rms": 1e-3}),
                                            ("poiseuille", {}), ("slab", {"n_x": 12, "n_y": 24, "shape": "cosine"})])
def test_cluster_lists_give_the_same_forces(name, overrides):
    # Shared lists change only the order of the pair sums: n and a agree to float32 rounding. n is
    # a sum of positive terms (1e-5 relative, ~100 terms of 6e-8 each), compared after 20 steps; a is
    # a sum of pressure and viscous terms that cancel, so its rounding is measured against the
    # largest |a| (1e-4), at the first force pass (after it, the rounding moves the particles, and
    # the slab's stiff pair forces turn a position's last bit into 2e-4 of the largest |a|); a
    # missed or doubled neighbour changes n by one kernel value, ~1e-2
    results = []
    for cluster in (1, 8):
        solver, _, setup = solver_for(name, overrides, cluster=cluster)
        dt = min(setup.model.dt_limits().values())
        solver.initialise(dt)
        order = np.argsort(solver.state.pid.numpy())
        a = solver.state.a.numpy()[order]
        solver.advance(dt, 0, 20)
        solver.check()
        order = np.argsort(solver.state.pid.numpy())
        results.append((solver.state.n.numpy()[order], a))
    (n1, a1), (n8, a8) = results
    assert np.allclose(n8, n1, rtol=1e-5)
    assert np.abs(a8 - a1).max() <= 1e-4 * np.abs(a1).max()


@pytest.mark.parametrize("cluster,reorder", [(8, False), (0, True), (65, True)])
def test_bad_cluster_is_rejected(cluster, reorder):
    box = get_scenario("box")
    setup = box.setup(resolve(box.params, {"dim": 2, "n_side": 8}))
    with pytest.raises(ParameterError, match=f"parameter 'cluster' = {cluster}"):
        Solver(model=setup.model, state=State.from_numpy(setup.model.fields, setup.particles, "cpu"),
               domain=setup.domain, device="cpu", reorder=reorder, cluster=cluster)


CELL_CASES = {
    "box": {"dim": 3, "n_side": 10, "v_rms": 1e-3, "density": "continuity", "t_out": (0.5, 1.0)},  # periodic 3D
    "taylor_green": {"n_side": 20, "perturb": 0.05, "t_end": 0.1, "outputs": 1, "method": "wcsph", "kernel": "quintic",
                     "h_over_dx": 1.0},  # periodic 2D, re-sorted
    "poiseuille": {"dim": 3, "n_across": 10, "t_out": (0.01,)},  # walls: a non-periodic axis
    "wall_drop": {"n_x": 24, "n_y": 12, "drop_radius": 4e-5, "kT": 1e-15, "t_out": (2e-3,)},  # two phases, noise
}


@pytest.mark.parametrize("name", CELL_CASES)
def test_the_cell_pass_gives_the_numbers_of_the_lists(name, device, tmp_path):
    # The passes over cells visit the candidates of the list's query in its order (the grid's
    # cells z, y, x, each cell's particles in their sorted order) and keep the same pairs, so every
    # sum is the same sum: equal bit for bit, not only to rounding
    results = {search: run(get_scenario(name), CELL_CASES[name], out_dir=str(tmp_path / search), device=device,
                           quiet=True, log=lambda *_: None, search=search) for search in ("lists", "cells")}
    assert results["cells"].steps == results["lists"].steps > 0
    for field, values in results["lists"].final.items():
        assert np.array_equal(results["cells"].final[field], values), field
    assert not np.array_equal(results["lists"].final["x"], get_scenario(name).setup(
        resolve(get_scenario(name).params, CELL_CASES[name])).particles["x"].astype(np.float32))  # it moved


@pytest.mark.parametrize("options,match", [({"search": "trees"}, "parameter 'search' = 'trees'"),
                                           ({"search": "cells", "reorder": False}, "reorder = False"),
                                           ({"search": "cells", "cluster": 8}, "cluster = 8")])
def test_bad_search_is_rejected(options, match):
    box = get_scenario("box")
    setup = box.setup(resolve(box.params, {"dim": 2, "n_side": 8}))
    with pytest.raises(ParameterError, match=match):
        Solver(model=setup.model, state=State.from_numpy(setup.model.fields, setup.particles, "cpu"),
               domain=setup.domain, device="cpu", **options)


def test_cells_over_mpi_slabs_are_refused_before_any_work(tmp_path):
    class TwoRanks:  # stands for an MPI communicator: the refusal comes before any message
        def Get_rank(self):
            return 0

        def Get_size(self):
            return 2

    with pytest.raises(ParameterError, match="--search cells runs on one device; over 2 MPI slabs"):
        run(get_scenario("box"), {"dim": 2}, out_dir=str(tmp_path), comm=TwoRanks(), search="cells")
    assert not any(tmp_path.iterdir())
