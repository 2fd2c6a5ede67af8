"""The decomposition of a run on one device: every particle owned, nothing to exchange (the
solver's default; warpsph.parallel.halo.SlabHalo is an MPI rank's)."""

import numpy as np

from warpsph.domain import Domain


def sorted_by_id(host: dict) -> dict:
    """Host arrays reordered by particle id (by member, then id, where they hold ``member``)."""
    order = np.lexsort((host["pid"], host["member"])) if "member" in host else np.argsort(host["pid"], kind="stable")
    return {k: v[order] for k, v in host.items()}


class WholeDomain:
    """Every particle on one device: nothing to exchange (the decomposition of a one-rank run)."""

    rank = 0
    sorts = False  # particles are sorted into cell order by the solver's grid
    exchanges = False  # no halo

    def local_domain(self, domain: Domain) -> Domain:
        return domain

    def owned(self, solver) -> int:
        return solver.state.count

    def exchange(self, solver, names):
        pass

    def any(self, flag: bool) -> bool:
        return flag

    def redistribute(self, solver) -> bool:
        return False

    def faults(self, fault: np.ndarray) -> np.ndarray:
        return fault[None]

    def gather(self, solver, names, wrap: bool = False) -> dict:
        return sorted_by_id(solver.state.to_numpy(names))

    def broadcast(self, values: dict) -> dict:
        return values

    def migrations(self) -> int:
        return 0
