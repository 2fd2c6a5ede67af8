"""What a scenario module provides: parameters, an initial set-up (particles, a model, a domain),
an analysis of its frames, and the check of that analysis against the scenario's reference."""

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from warpsph.geometry import fill
from warpsph.model import Fluid, Model
from warpsph.params import Param, ParameterError
from warpsph.solver import Domain
from warpsph.terms.continuity import Continuity
from warpsph.terms.density_diffusion import DensityDiffusion
from warpsph.terms.pressure import Pressure
from warpsph.terms.shifting import Shifting
from warpsph.terms.viscosity import Viscosity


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


def solid_and_fluid(bodies, domain: Domain, fluid: Fluid, *, solid_phase: int, fluid_phase=None) -> tuple:
    """(particles, filling) of ``bodies`` (warpsph.geometry.Body) in ``domain``, on the fluid's
    lattice (warpsph.geometry.fill): x, v (each body's velocity at t = 0, the fluid at rest), phase
    (``solid_phase`` for solids, ``fluid_phase(x)`` or 0 for the fluid), body, wall_normal and
    wall_depth, the fields of the walls term, and with slip wall_tangent and wall_curvature."""
    phase = fluid.phases[solid_phase]
    if not phase.solid:
        slipping = [b.name for b in bodies if b.slip > 0]
        raise ParameterError(f"solid_phase = {solid_phase}: phase {phase.name!r} is not solid; bodies"
                             + (f" (and the slip lengths of {', '.join(map(repr, slipping))})" if slipping else "")
                             + " belong to a phase with solid=True")
    f = fill(bodies, domain, fluid.dx, fluid.dim, fluid.support)
    v = np.zeros_like(f.x)
    for k, b in enumerate(bodies):
        v[f.body == k] = b.velocity_at(0.0)
    phase = np.full(len(f.x), solid_phase)
    phase[f.fluid] = fluid_phase(f.x[f.fluid]) if fluid_phase is not None else 0
    particles = {"x": f.x, "v": v, "phase": phase, "body": f.body, "wall_normal": f.normal, "wall_depth": f.depth}
    if any(b.slip > 0 for b in bodies):  # Navier walls take the curvature of the surface (warpsph.terms.navier_slip)
        particles.update(wall_tangent=f.tangent, wall_curvature=f.curvature)
    return particles, f


COMMON = {  # parameters every fluid scenario shares
    "dim": Param(2, "", "spatial dimension", choices=(2, 3)),
    "kernel": Param("quintic", "", "smoothing kernel", choices=("quintic", "wendland_c2")),
    "h_over_dx": Param(1.0, "", "smoothing length / particle spacing", low=0.8, high=3.0),
    "mach": Param(0.1, "", "expected largest speed / sound speed", low=0.0, low_open=True, high=0.3),
    "eos": Param("linear", "", "equation of state", choices=("linear", "tait")),
    "density": Param("summation", "", "number density by summation (a density pass) or by the continuity "
                     "equation in the force pass (re-summed at every list build)", choices=("summation", "continuity")),
    "viscous_renormalise": Param(True, "", "scale mu so the viscous Laplacian is exact on the initial lattice"),
    "dt": Param(0.0, "s", "fixed time step; 0 takes it from the stability limits", low=0.0),
    "shifting": Param(0.0, "", "particle-shifting coefficient A (du = -A h v_max grad C; 2 is usual); 0: off",
                      low=0.0, high=10.0),
    "delta": Param(0.0, "", "density-diffusion coefficient delta (0.1 is usual; needs density = continuity); 0: off",
                   low=0.0, high=1.0),
}


def fluid_terms(p: dict, *, nu: float, p_background: float = 0.0, free_surface: bool = True) -> list:
    """The terms of the COMMON parameters: pressure (``eos``), viscosity (``nu`` [m^2/s], none at
    0; ``viscous_renormalise``), the density method (``density``) and, where their coefficients
    are > 0, particle shifting (``shifting``; ``free_surface``: whether the scene may have one)
    and density diffusion (``delta``)."""
    terms = [Pressure(eos=p["eos"], p_background=p_background)]
    if nu > 0:
        terms.append(Viscosity(nu=nu, renormalise=p["viscous_renormalise"]))
    if p["density"] == "continuity":
        terms.append(Continuity())
    if p["shifting"] > 0:
        terms.append(Shifting(coefficient=p["shifting"], free_surface=free_surface))
    if p["delta"] > 0:
        if p["density"] != "continuity":
            raise ParameterError(f"parameter 'delta' = {p['delta']!r}: density diffusion acts on the continuity "
                                 "equation; set density = continuity, or delta = 0")
        terms.append(DensityDiffusion(delta=p["delta"]))
    return terms
