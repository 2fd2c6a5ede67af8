"""A solver on a set-up's particles, ready to step: calibrated on the initial lattice and its
Verlet list built, on one device or on an MPI rank's slab (the run loop's start, and that of
an analysis that sets a solver on a stored frame)."""

import warp as wp

from warpsph.solver import Solver
from warpsph.state import State


def start(setup, device, *, comm=None, split_axis=None, checkpoint=None, search: str = "lists") -> Solver:
    """A solver on the set-up's particles, calibrated on the initial lattice, with the Verlet list
    built: on one device, or on this rank's slab of ``comm`` (rank 0 calibrates on the global
    lattice and broadcasts: the same values as one rank, bit for bit). ``checkpoint``: arrays of a
    restart, which replace the initial state; ``search``: the neighbour search (Solver)."""
    model = setup.model
    if comm is None:
        device = str(wp.get_device(device))
        solver = Solver(model=model, state=State.from_numpy(model.fields, setup.particles, device),
                        domain=setup.domain, device=device, search=search)
        solver.calibrate(solver.lattice_calibration(), setup.density)
        if checkpoint is not None:
            for name in solver.state.primary():
                getattr(solver.state, name).assign(checkpoint[name])
            solver.build_neighbours(sort=solver.reorder, from_built=True)  # the order and list the run had
        return solver
    from warpsph.parallel.decomposition import plan_slabs
    from warpsph.parallel.halo import SlabHalo
    from warpsph.parallel.launch import rank_device

    slabs = plan_slabs(setup.domain, model.fluid.dim, model.fluid.support, comm.Get_size(), split_axis)
    device = rank_device(comm, device)
    part = SlabHalo(comm, slabs, model.fields, setup.domain, device)
    values = None
    if part.rank == 0:
        values = Solver(model=model, state=State.from_numpy(model.fields, setup.particles, device), domain=setup.domain,
                        device=device, graph=False).lattice_calibration()
    values = part.broadcast(values)
    initial = State.from_numpy(model.fields, setup.particles, "cpu")
    host = checkpoint if checkpoint is not None else initial.to_numpy(initial.primary())
    solver = Solver(model=model, state=part.distribute(host, "x" if checkpoint is None else "x_built"),
                    domain=setup.domain, device=device, decomposition=part, search=search)
    solver.calibrate(values, setup.density)
    solver.build_neighbours(sort=False, from_built=checkpoint is not None)
    return solver
