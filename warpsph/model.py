"""The model of a run: the fluid, its phases and the terms a scenario switched on (host side, SI
units), and the particle fields they need.

``Fluid`` holds what every weakly compressible SPH fluid has; the terms (warpsph.terms) hold the
rest. ``Model`` joins them, checks them against each other, gives the time-step limits and the
device constants, and its step plan (``Model.plan``, warpsph.plan: checked here, at construction);
the kernels are made from it (warpsph.engine). It does not change during a run, except by the
calibration on the initial lattice (``Solver.calibrate``).
"""

from dataclasses import dataclass, replace
import math

import numpy as np
import warp as wp

from warpsph.kernels.geometry import PeriodicBox
from warpsph.kernels.philox import seed_key, seed_round_keys, vec2u
from warpsph.kernels.smoothing import get_kernel
from warpsph.params import ParameterError
from warpsph.plan import StepPlan
from warpsph.terms import Boundary, Field, ordered

SPEED_MARGIN = 1.5  # particles up to this many times v_max stay inside the Verlet skin between checks

# the particle fields of every model (units as UDUNITS strings, d the dimension)
CORE_FIELDS = (
    Field("x", wp.vec3, "m", "position", halo="drift", output="position"),
    Field("x_carry", wp.vec3, "m", "rounding error of x, for compensated summation"),
    Field("v", wp.vec3, "m s-1", "velocity", halo="drift", output="velocity"),
    Field("v_carry", wp.vec3, "m s-1", "rounding error of v, for compensated summation"),
    Field("a", wp.vec3, "m s-2", "acceleration at the last force evaluation"),
    Field("mass", float, "kg", "mass"),
    Field("phase", wp.int32, "", "phase index (Fluid.phases)", output="species"),
    Field("pid", wp.int32, "", "persistent particle id (keys the noise)", output="id"),
    Field("x_built", wp.vec3, "m", "position at the last Verlet-list build"),
    Field("n", float, "m-d", "number density", primary=False, halo="density", output="number_density"),
    Field("rho", float, "kg m-d", "density", primary=False, halo="density", output="density"),
    Field("p", float, "N m1-d", "pressure (Pa in 3D, N/m in 2D)", primary=False, halo="density", output="pressure"),
)


@dataclass(frozen=True)
class Phase:
    """One phase: a fluid of reference density ``rho0`` [kg/m^d] (None: the fluid's) and kinematic
    viscosity ``nu`` [m^2/s] (None: the viscosity term's), or a solid."""

    name: str
    rho0: float | None = None
    solid: bool = False
    nu: float | None = None


@dataclass(frozen=True)
class Fluid:
    """What every weakly compressible SPH fluid needs (SI units).

    Phases share the bulk modulus rho0 c^2, so fluid phase k has sound speed c (rho0 / rho0_k)^(1/2),
    and its viscosity is rho0_k nu_k (nu_k its own, or the viscosity term's nu)."""

    dim: int  # 2 or 3
    kernel: str  # smoothing kernel name (kernels.smoothing.KERNELS)
    h: float  # smoothing length [m]
    dx: float  # initial particle spacing [m]
    rho0: float  # reference density [kg/m^d]
    sound_speed: float  # [m/s]
    v_max: float  # expected largest speed [m/s], for the acoustic limit and the list schedule
    phases: tuple = (Phase("fluid"),)
    seed: int = 0  # run seed: the Philox key of every random number

    @property
    def support(self) -> float:
        """Kernel support radius r_c [m]."""
        return get_kernel(self.kernel).support(self.h)

    def densities(self) -> np.ndarray:
        """Reference density of each phase [kg/m^d] (solids: the fluid's)."""
        return np.array([self.rho0 if ph.rho0 is None else ph.rho0 for ph in self.phases], dtype=float)

    def viscosities(self, nu: float) -> np.ndarray:
        """Kinematic viscosity of each phase [m^2/s]: its own, or ``nu`` (the viscosity term's; a
        solid's too)."""
        return np.array([nu if ph.nu is None or ph.solid else ph.nu for ph in self.phases], dtype=float)

    def solid(self) -> np.ndarray:
        """1 for each solid phase, 0 for each fluid one."""
        return np.array([int(ph.solid) for ph in self.phases], dtype=np.int32)

    def lightest(self) -> float:
        """The smallest density of a fluid phase [kg/m^d]."""
        return float(self.densities()[self.solid() == 0].min())


MEMBER = Field("member", wp.int32, "", "ensemble member (a batched ensemble's particle group)", primary=False)


class Model:
    """A fluid and its terms (keyword arguments ``fluid``, ``terms``); see the module docstring.

    ``seeds``: the run seeds of the members of a batched ensemble, one set of particles each in the
    same launches (warpsph.run); None: one run, of ``fluid.seed``. Batched models have the particle
    field ``member`` and one Philox key per member."""

    def __init__(self, *, fluid: Fluid, terms, seeds=None):
        self.fluid = fluid
        self.terms = ordered(terms)
        self.seeds = (fluid.seed,) if seeds is None else tuple(int(s) for s in seeds)
        self.check()
        fields = [f for t in self.terms for f in t.fields] + ([MEMBER] if self.batched else [])
        self.fields = merge_fields(CORE_FIELDS, fields)
        self.plan = StepPlan.of(self)  # what a step runs (warpsph.plan)
        boundaries = [t for t in self.terms if isinstance(t, Boundary)]
        if len(boundaries) > 1:
            raise ParameterError(f"terms {', '.join(repr(t.name) for t in boundaries)} are each a boundary of solid "
                                 "bodies; a model may have one")
        self.boundary = boundaries[0] if boundaries else None  # the term that holds the solid bodies (terms.Boundary)

    @property
    def members(self) -> int:
        return len(self.seeds)

    @property
    def batched(self) -> bool:
        """Several members in one state (the neighbour search, noise keys and list builds per member)."""
        return len(self.seeds) > 1

    def check(self):
        f = self.fluid
        if f.dim not in (2, 3):
            raise ParameterError(f"parameter 'dim' = {f.dim!r} is not allowed: must be 2 or 3")
        rho = f.densities()
        if not np.all(rho > 0) or not np.any(f.solid() == 0):
            raise ParameterError(f"phases: at least one fluid phase and a positive density for each are needed; got "
                                 f"{[(ph.name, ph.rho0, ph.solid) for ph in f.phases]}")
        for name, value in (("h", f.h), ("dx", f.dx), ("rho0", f.rho0), ("sound_speed", f.sound_speed)):
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(f"parameter {name!r} = {value!r} is not allowed: must be > 0")
        for t in self.terms:
            t.check(self)

    def term(self, name: str):
        """The term called ``name``, or None when the model does not list it."""
        return next((t for t in self.terms if t.name == name), None)

    def has(self, name: str) -> bool:
        return self.term(name) is not None

    def equation_of_state(self):
        """The ``@wp.func`` (i, particles, constants) that sets rho_i and P_i from n_i (``Term.equation_of_state``)."""
        closing = [f for f in (t.equation_of_state() for t in self.terms) if f is not None]
        if len(closing) != 1:
            raise ParameterError(f"a fluid model needs one term with an equation of state (the pressure, "
                                 f"warpsph.terms.pressure.Pressure); got {len(closing)}")
        return closing[0]

    def inputs(self, term) -> dict:
        """The inputs ``term`` declares (``Term.inputs``: name -> "term.parameter"), each the value of
        that parameter of the listed term, or None where the model does not list it."""
        out = {}
        for name, source in term.inputs.items():
            other, parameter = source.split(".")
            found = self.term(other)
            out[name] = None if found is None else getattr(found, parameter)
        return out

    def replace(self, *, fluid=None, terms=None) -> "Model":
        """A model with another fluid or other terms."""
        return Model(fluid=fluid or self.fluid, terms=self.terms if terms is None else terms,
                     seeds=self.seeds if self.batched else None)

    def batch(self, seeds) -> "Model":
        """This model for the members of seeds ``seeds`` (a batched ensemble when more than one)."""
        return Model(fluid=replace(self.fluid, seed=int(seeds[0])), terms=self.terms, seeds=seeds)

    def with_fluid(self, **changes) -> "Model":
        return self.replace(fluid=replace(self.fluid, **changes))

    def dt_limits(self) -> dict:
        """Every term's time-step limits [s], by name."""
        limits = {}
        for t in self.terms:
            limits.update(t.dt_limits(self))
        return limits

    def list_schedule(self, dt: float, skin: float) -> tuple:
        """(steps between checks of the Verlet list, displacement [m] since the build that rebuilds
        it) for steps of dt [s] and a skin of ``skin`` r_c. Checks come as often as a particle at
        SPEED_MARGIN v_max needs to cover 3/10 of the skin (skin r_c / 2 - skin r_c / 5), at most
        every 50 steps; the trigger takes what the whole number of steps leaves, skin r_c / 2 -
        every x reach (at least skin r_c / 5), so that such a particle stays within the drift's
        limit (skin r_c / 2) of its position at the build, with builds as rare as that allows."""
        half, least = 0.5 * skin * self.fluid.support, 0.2 * skin * self.fluid.support
        reach = SPEED_MARGIN * self.fluid.v_max * dt
        every = int(np.clip((half - least) / max(reach, 1e-300), 1, 50))
        return every, max(least, half - every * reach)

    def signature(self) -> tuple:
        """What the compiled kernels depend on."""
        return (self.fluid.kernel, tuple((f.name, str(f.dtype)) for f in self.fields),
                tuple((t.name, type(t).__qualname__, t.key(self)) for t in self.terms), self.batched)

    def constants(self, types, *, box: PeriodicBox, half_skin: float, device):
        """The device constants (``types.Constants``, warpsph.engine): the kernel, the box, the
        phase tables and each term's ``Constants`` under its name."""
        f = self.fluid
        m = types.Constants()
        m.kernel = get_kernel(f.kernel).constants(f.dim, f.h)
        m.box = box
        m.half_skin = half_skin
        m.axes = wp.vec3(1.0, 1.0, 1.0 if f.dim == 3 else 0.0)
        m.round_keys = seed_round_keys(self.seeds[0])
        m.keys = wp.array(np.array([tuple(seed_key(seed)) for seed in self.seeds], dtype=np.uint32), dtype=vec2u,
                          device=device)
        m.member_built = wp.ones(self.members, dtype=wp.int32, device=device)
        m.phase_solid = wp.array(f.solid(), dtype=wp.int32, device=device)
        m.phase_rho0 = wp.array(f.densities().astype(np.float32), dtype=float, device=device)
        for t in self.terms:
            if t.Constants is not None:
                setattr(m, t.name, t.constants(self, device))
        return m


def merge_fields(core, extra) -> tuple:
    """Core fields, then the terms' (a term may declare a core field again, e.g. n as primary
    under the continuity equation: the last declaration wins)."""
    out = {f.name: f for f in core}
    for f in extra:
        if f.name in out and out[f.name].dtype != f.dtype:
            raise ValueError(f"field {f.name!r} declared with two types: {out[f.name].dtype} and {f.dtype}")
        out[f.name] = f
    return tuple(out.values())
