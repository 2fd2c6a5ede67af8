"""The members of a batched ensemble (warpsph.run.run_batch): their set-ups as one state, and
the host arrays of that state apart again."""

from dataclasses import replace

import numpy as np

from warpsph.params import ParameterError


def batch(setups, seeds):
    """The set-ups of an ensemble's members (seeds ``seeds``) as one: their particles one member
    after another (field ``member``, ids counted per member), the model of their seeds. Members
    share one lattice, model, domain and schedule, so that they share member 0's calibration;
    what a seed draws (the noise, initial velocities) may differ."""
    first = setups[0]
    for k, other in enumerate(setups[1:], 1):
        same = {"fields": sorted(other.particles) == sorted(first.particles),
                "initial positions": np.array_equal(other.particles["x"], first.particles["x"]),
                "phases": np.array_equal(other.particles.get("phase", 0), first.particles.get("phase", 0)),
                "model": (replace(other.model.fluid, seed=0), repr(other.model.terms))
                == (replace(first.model.fluid, seed=0), repr(first.model.terms)),
                "domain, output times or time step": (other.domain, tuple(other.t_out), other.dt)
                == (first.domain, tuple(first.t_out), first.dt),
                "initial density": (other.density is None and first.density is None)
                or np.array_equal(np.asarray(other.density, dtype=float), np.asarray(first.density, dtype=float))}
        wrong = [what for what, ok in same.items() if not ok]
        if wrong:
            raise ParameterError(f"--ensemble: member {k} (seed {seeds[k]}) differs from member 0 in its "
                                 f"{', '.join(wrong)}; the members of a batched ensemble share one set-up, their "
                                 "seeds drawing only their noise and initial velocities")
    sizes = [len(s.particles["x"]) for s in setups]
    particles = {name: np.concatenate([np.asarray(s.particles[name]) for s in setups]) for name in first.particles}
    particles["pid"] = np.concatenate([np.asarray(s.particles.get("pid", np.arange(n)), dtype=np.int32)
                                       for s, n in zip(setups, sizes)])
    particles["member"] = np.repeat(np.arange(len(setups), dtype=np.int32), sizes)
    return replace(first, particles=particles, model=first.model.batch(seeds))


def split_members(host: dict, members: int) -> list:
    """Host arrays (in id order, with ``member`` where there are several members) split per member."""
    if members == 1:
        return [host]
    cuts = np.searchsorted(host["member"], np.arange(1, members))
    return [{k: v for k, v in zip(host, parts) if k != "member"}
            for parts in zip(*(np.split(v, cuts) for v in host.values()))]
