"""What a scenario module provides: parameters, an initial set-up (particles, a model, a domain),
an analysis of its frames, and the check of that analysis against the scenario's reference; and
the particles of solid bodies in a fluid (``solid_and_fluid``). The parameters every fluid
scenario shares and the terms they switch on are warpsph.terms.common's."""

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from warpsph.domain import Domain
from warpsph.geometry import fill
from warpsph.model import Fluid, Model
from warpsph.params import ParameterError


@dataclass
class Setup:
    """Initial particles and model of one run."""

    particles: dict  # host arrays of the model's fields (x, v, phase, wall_normal, ...)
    model: Model
    domain: Domain
    t_out: tuple  # output times [s]; the run ends at the last
    dt: float = 0.0  # fixed time step [s]; 0 chooses it from the stability limits
    density: object = None  # initial density of each particle [kg/m^d] (sets its mass); None: its phase's rho0
    porosity: tuple = ()  # (represented by the fluid particles, geometric) where solids fill part of the domain
    frame_fields: tuple | None = None  # output names of the fields each frame stores (position among them); None: all


@dataclass(frozen=True)
class Check:
    """One measured quantity of a run against its reference: it passes when ``value <= bound``
    (a NaN fails). ``quantity`` says what was measured, in its units, ``reference`` against what."""

    quantity: str  # e.g. "relative L2 error of v_x at t = 1 s"
    value: float
    bound: float
    reference: str  # e.g. "the start-up series of Morris et al. (1997)"

    @property
    def passed(self) -> bool:
        return bool(self.value <= self.bound)

    def line(self) -> str:
        return (f"check: {self.quantity}, against {self.reference}: {self.value:.3g} (bound {self.bound:.3g}) "
                + ("PASS" if self.passed else "FAIL"))

    def as_dict(self) -> dict:
        return {"quantity": self.quantity, "value": float(self.value), "bound": float(self.bound),
                "reference": self.reference, "passed": self.passed}


@dataclass
class Scenario:
    """A named set-up: ``setup(params) -> Setup``; ``analyse(params, frames) -> dict`` of results;
    ``check(params, results) -> [Check, ...]``, the verdict a run prints at its end. A problem that
    is not a particle flow (nonlocal diffusion) brings its own ``runner``."""

    name: str
    doc: str
    params: dict  # name -> Param
    setup: Callable | None  # None for a scenario with its own runner
    analyse: Callable | None = None
    check: Callable | None = None
    view: dict = field(default_factory=dict)  # default camera for movies
    runner: Callable | None = None  # runner(params, out_dir=, device=, log=) -> (path, results), bypassing run()
    count: Callable | None = None  # count(params): its particles, from the parameters alone (with COMMON's):
    # the memory check before the set-up is made (warpsph.run.lower_estimate)


def solid_and_fluid(bodies, domain: Domain, fluid: Fluid, *, solid_phase: int, fluid_phase=None, points=None) -> tuple:
    """(particles, filling) of ``bodies`` (warpsph.geometry.Body) in ``domain``, on the fluid's
    lattice or at ``points`` (warpsph.geometry.fill): x, v (each body's velocity at t = 0, the fluid
    at rest), phase (``solid_phase`` for solids, ``fluid_phase(x)`` or 0 for the fluid), body, wall_normal and
    wall_depth, the fields of the walls term, and with slip wall_tangent and wall_curvature."""
    phase = fluid.phases[solid_phase]
    if not phase.solid:
        slipping = [b.name for b in bodies if b.slip > 0]
        raise ParameterError(f"solid_phase = {solid_phase}: phase {phase.name!r} is not solid; bodies"
                             + (f" (and the slip lengths of {', '.join(map(repr, slipping))})" if slipping else "")
                             + " belong to a phase with solid=True")
    f = fill(bodies, domain, fluid.dx, fluid.dim, fluid.support, points=points)
    v = np.zeros_like(f.x)
    for k, b in enumerate(bodies):
        v[f.body == k] = b.velocity_at(0.0)
    phase = np.full(len(f.x), solid_phase)
    phase[f.fluid] = fluid_phase(f.x[f.fluid]) if fluid_phase is not None else 0
    particles = {"x": f.x, "v": v, "phase": phase, "body": f.body, "wall_normal": f.normal, "wall_depth": f.depth}
    if any(b.slip > 0 for b in bodies):  # Navier walls take the curvature of the surface (warpsph.terms.navier_slip)
        particles.update(wall_tangent=f.tangent, wall_curvature=f.curvature)
    return particles, f
