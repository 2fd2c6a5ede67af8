"""Total momentum of a periodic box without walls or body force is conserved to float32 rounding."""

import numpy as np
import pytest

from warpsph.run import solver_for


@pytest.mark.parametrize("dim,n_side", [(2, 16), (3, 7)])
def test_momentum_conserved_over_1000_steps(dim, n_side, device):
    solver, _, setup = solver_for("box", {"dim": dim, "n_side": n_side, "v_rms": 1e-3, "nu": 1e-4}, device)
    state = solver.state
    dt = min(setup.model.dt_limits().values())
    solver.initialise(dt)

    def momentum():
        return (state.mass.numpy()[:, None] * state.v.numpy().astype(np.float64)).sum(axis=0)

    scale = (state.mass.numpy() * np.linalg.norm(state.v.numpy(), axis=1)).sum()  # sum m |v|
    p0 = momentum()
    v0 = state.v.numpy().copy()
    for step in range(1000):
        solver.advance(dt, step, 1)
    solver.check()
    drift = np.linalg.norm(momentum() - p0) / scale
    # pair forces are antisymmetric bit for bit; what is left is the rounding of the per-particle
    # sums (~ 1e-7 relative each, random in sign): the bound is 1e-6 per 1000 steps
    assert drift < 1e-6, drift
    assert np.abs(state.v.numpy() - v0).max() > 1e-2 * np.abs(v0).max()  # the flow did evolve
