"""Physical terms: each one module, each declared once.

A term is a frozen dataclass whose fields are its parameters (SI units). Its class says what the
engine needs to know about it:

- ``name``: the name a model knows it by, and the field of the model's device constants
  (``m.<name>``) that holds its ``Constants`` struct;
- ``fields``: the per-particle arrays it needs (``Field``), which of them define a run
  (checkpointed, sent with halos) and which travel with the halo at each step;
- ``requires``: the terms it cannot act without (the random stress: the viscosity), and
  ``conflicts``: the terms it cannot run beside, each with the reason (checked once, ``ordered``);
- ``inputs``: the parameters of other terms it reads (``Model.inputs``: None where that term is
  not listed); a term reads no other term's parameters but these;
- ``check``, ``dt_limits``, ``constants``: its input checks, its time-step limits and its device
  constants, from the model it is part of;
- ``hooks``: the ``@wp.func`` pieces it adds to the force pass (``Hooks``), and ``stages``: the
  kernels of its own it adds to the step (``Stage``, at a step point ``At``).

A ``Boundary`` is a term that holds the model's solid bodies (walls, a membrane): the engine, the
solver and the run loop reach them through its protocol alone.

A term is one registration (``register``). ``ORDER`` is the order of the terms' pair
contributions in the force pass; a term registered from outside (a plug-in) comes after those it
lists, in the order of registration. A model lists the terms it wants; a term that is not listed
is not compiled, and costs nothing. What a model's step runs is its plan (warpsph.plan).
warpsph.terms imports the terms of warpsph, which import these declarations from here.
"""

from dataclasses import dataclass, field
from enum import Enum
from typing import Any, ClassVar

import numpy as np
import warp as wp

from warpsph.params import ParameterError


@dataclass(frozen=True)
class Field:
    """A per-particle array: the state's ``name`` attribute and the kernels' ``s.<name>``."""

    name: str
    dtype: Any  # Warp type: wp.vec3, float, wp.int32
    unit: str  # UDUNITS string, "d" for the dimension ("kg m-d")
    doc: str
    primary: bool = True  # defines a run: checkpointed, and copied to halos at every list build
    halo: str = ""  # also refreshed on halo copies at every step: after the "drift" or the "density" pass
    output: str = ""  # its name in H5MD output frames ("" for none)


@dataclass(frozen=True)
class Hooks:
    """What a term adds to the force pass, the fused loop over each fluid particle's neighbours.

    The pass keeps, for particle i, a struct ``sums`` of running sums (the fields of ``Hooks.sums``, zero at
    the start, with the core's: i, vi, inv_ni, inv_mi, phase_i, acc [m/s^2], force [N]) and, for
    each neighbour j, a struct ``pair`` of pair quantities (``pair_fields``, with the core's: j, r_ij,
    r, grad_w, and the view of j: v_ij, inv_nj, p_j, solid; xi, sign where a term draws pair
    noise). Hooks, each a ``@wp.func`` that returns its first argument, updated:

    - ``begin(sums, i, particles, constants, control) -> sums``: quantities of particle i, before the loop;
    - ``view(pair, sums, particles, constants) -> pair``: how neighbour j is seen (a wall's ghost velocity); one term at most;
    - ``prepare(pair, sums, particles, constants, control) -> pair``: a pair quantity other terms use (the friction gamma_ij);
    - ``pair(sums, pair, particles, constants, control) -> sums``: the pair's contribution to the sums;
    - ``finish(sums, i, particles, constants, control) -> sums``: after the loop, where sums.acc is i's acceleration with every pair
      force: the term adds its own acceleration (a body force) or writes its outputs (dC/dt);
    - ``virial(f, pair, sums, particles, constants) -> f``: adds the pair force [N] for the stress (fluid pairs only).
    """

    sums: dict = field(default_factory=dict)
    pair_fields: dict = field(default_factory=dict)
    begin: Any = None
    view: Any = None
    prepare: Any = None
    pair: Any = None
    finish: Any = None
    virial: Any = None


class At(Enum):
    """The points of a step where a term's own kernel (``Stage``) runs (warpsph.plan)."""

    START = "start"  # before the first kick, per particle (a moving body's velocity for the drift)
    DRIFT = "drift"  # in place of the velocity Verlet drift, per particle (the transport velocity)
    DENSITY = "density"  # in place of the density summation (the continuity equation)
    AFTER_DENSITY = "after density"  # after the density, before the force pass (the walls' pressure)
    END = "end"  # after the second kick, per particle (the solute's Euler step)
    BUILD = "build"  # after each list build (the continuity equation re-sums n)
    CALIBRATE = "calibrate"  # when the term measures the initial lattice (Term.measure)


STAGE_KINDS = ("neighbours", "particles", "core")


@dataclass(frozen=True)
class Stage:
    """A kernel of a term's own in the step plan (kernels.passes makes it).

    ``at``: the step point where it runs (``At``). ``kind``: "neighbours" (``hooks`` = select,
    begin, pair, finish, as kernels.passes.neighbour_pass; ``out_dtype`` the element of its result
    array), "particles" (``hooks`` = (update,): update(i, particles, constants, control) of particle i alone) or "core"
    (``hooks`` = (name,): the engine's kernel of that name, warpsph.plan.CORE_KERNELS). ``halo``:
    the fields refreshed on halo copies after it. Which stages join the step's per-particle
    kernels is the plan's (warpsph.plan)."""

    at: At
    name: str
    kind: str
    hooks: tuple
    halo: tuple = ()
    out_dtype: Any = float

    def __post_init__(self):
        if not isinstance(self.at, At):
            raise ValueError(f"stage {self.name!r}: at = {self.at!r} is not a step point; allowed: "
                             + ", ".join(f"At.{a.name}" for a in At))
        if self.kind not in STAGE_KINDS:
            raise ValueError(f"stage {self.name!r}: kind {self.kind!r} is not one of {', '.join(STAGE_KINDS)}")


class Term:
    """Base of the physical terms (see the module docstring)."""

    name: ClassVar[str] = ""
    fields: ClassVar[tuple] = ()
    requires: ClassVar[tuple] = ()  # names of the terms it needs
    conflicts: ClassVar[dict] = {}  # name of a term it cannot run beside -> why (one sentence)
    inputs: ClassVar[dict] = {}  # its name for an input -> "term.parameter" of another term (Model.inputs)
    pair_noise: ClassVar[bool] = False  # draws the pair noise xi_ij (Philox) in the force pass
    Constants: ClassVar[Any] = None  # wp.struct type of the device constants, or None

    def key(self, model) -> tuple:
        """The options that change the compiled code (beyond the term being on)."""
        return ()

    def check(self, model):
        """Raise ``ParameterError`` naming the parameter, the value and what is allowed."""

    def dt_limits(self, model) -> dict:
        """Time-step limits [s] by name."""
        return {}

    def constants(self, model, device):
        """A ``Constants`` instance for ``device``."""
        return None

    def hooks(self, model) -> Hooks:
        return Hooks()

    def stages(self, model) -> tuple:
        return ()

    def equation_of_state(self):
        """The ``@wp.func`` (i, particles, constants) that sets rho_i and P_i from n_i, of the one term that closes
        the fluid (the pressure); None for the others."""
        return None

    def measure(self, results: dict, fluid: np.ndarray) -> dict:
        """Values measured on the initial lattice for ``calibrate`` (by name), from the results of this
        term's CALIBRATE stages (by stage name: an array over the owned particles; ``fluid``, True for
        the fluid ones)."""
        return {}

    def calibrate(self, constants, model, values: dict):
        """Change this term's device ``constants`` by the values measured on the initial lattice."""


# the fields of a boundary's solid particles that the solver reads (Solver.body_forces, faults)
BODY = Field("body", wp.int32, "", "a solid particle's body (index into the boundary's bodies; -1 for fluid)",
             output="body")
SOLID_FORCE = Field("solid_force", wp.vec3, "N", "the fluid's force on a solid particle (Solver.body_forces)",
                    primary=False)


class Boundary(Term):
    """A term that holds the model's solid bodies (one at most a model), and the protocol through
    which the engine, the solver and the run loop reach them. Beyond a term's declarations (its
    ``view`` hook says how a fluid particle sees a solid neighbour), a boundary has:

    - ``bodies``: objects with a ``name``, indexed by the particles' ``BODY`` field; its fields
      include ``BODY`` and ``SOLID_FORCE``;
    - ``reaction()``: ``@wp.func reaction(after, before, j, s) -> wp.vec3``, the force [N] on a
      solid particle from fluid neighbour j beyond the pair forces of the force pass: ``after``
      and ``before`` are j's running sums with and without that solid particle (the engine's
      solid-force pass sums, per solid particle, minus each fluid neighbour's pair force, and this);
    - ``moves_in_time()`` and ``control(constants, t, dt)``: the per-step control, which the solver
      calls before each step from t to t + dt [s] where the bodies move in time (their velocities
      and accelerations in the boundary's device ``constants``);
    - ``body_name(index)``: the name of a body, for faults and output (``Solver.body_forces``: the
      force and torque on each body, which the run loop writes).
    """

    bodies: tuple = ()

    def reaction(self):
        return no_reaction

    def moves_in_time(self) -> bool:
        return False

    def control(self, constants, t: float, dt: float):
        """Set the bodies' motion for the step from t to t + dt [s] in the device ``constants``."""

    def body_name(self, index: int) -> str:
        return self.bodies[index].name if 0 <= index < len(self.bodies) else f"#{index}"


@wp.func
def no_reaction(after: Any, before: Any, j: int, particles: Any):
    """A boundary whose force on the fluid is all in the pair forces."""
    return wp.vec3(0.0)


# the terms of warpsph in the order of their pair contributions to the force pass
ORDER = ["pressure", "pairwise", "continuity", "viscosity", "walls", "random_stress", "diffusion", "random_flux",
         "body_force", "transport_velocity", "shifting", "density_diffusion"]
TERMS: dict = {}  # name -> term class


def register(cls):
    """Make the term class ``cls`` known to models (a class decorator); a name that ``ORDER`` does
    not list (a plug-in's) takes the next place in the force pass."""
    if not cls.name or cls.name in TERMS and TERMS[cls.name] is not cls:
        raise ValueError(f"term {cls.__name__}: name {cls.name!r} is empty or taken by {TERMS.get(cls.name)}")
    TERMS[cls.name] = cls
    if cls.name not in ORDER:
        ORDER.append(cls.name)
    return cls


def ordered(terms) -> tuple:
    """``terms`` in ``ORDER``, each registered, none twice, each with what it requires and none
    beside a term it conflicts with."""
    names = [t.name for t in terms]
    for t in terms:
        if TERMS.get(t.name) is not type(t):
            raise ParameterError(f"term {type(t).__name__} ({t.name!r}) is not registered: decorate it with "
                                 "warpsph.terms.register")
        for need in t.requires:
            if need not in names:
                raise ParameterError(f"term {t.name!r} needs the term {need!r}, which the model does not list")
        for other, why in t.conflicts.items():
            if other in names:
                raise ParameterError(f"terms {t.name!r} and {other!r} cannot run together: {why}")
    if len(set(names)) != len(names):
        raise ParameterError(f"a model lists a term twice: {', '.join(names)}")
    return tuple(sorted(terms, key=lambda t: ORDER.index(t.name)))
