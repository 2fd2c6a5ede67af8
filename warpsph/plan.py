"""The step plan: what one step of a model runs, in order, made once from its terms' declarations.

A step (velocity Verlet, kick-drift-kick) is these kernels, each followed by a refresh of the
fields that halo copies need after it (several ranks; on one device nothing):

    first_half      per particle: the START stages, v += dt/2 a, the drift (x += dt v, or the
                    DRIFT stage's), the list's flag of a particle past its trigger, and the
                    DENSITY stages up to their first neighbour pass (n += dt dn/dt, rho, P)
    number_density  where no term has a DENSITY stage: n = sum_j W_ij, rho and P
    <term>_<stage>  the DENSITY stages not joined to the first half, then the AFTER_DENSITY ones
    force           the force pass: every term's hooks in one loop over the neighbours
    clock           the step's index, once per member
    second_half     per particle: v += dt/2 a, the END stages

Between two steps of one ``Solver.advance`` the second half of the one and the first half of
the next are one kernel (``joined_halves``): the same updates of each particle in the same order.
Two more sequences are plans of their own, which the solver replays as it does the step's:

    list build      migrate (the particles to the MPI rank that owns them), neighbour_list (sort
                    into cell order, the Verlet list), the BUILD stages (the continuity
                    equation re-sums n)
    calibration     on the initial lattice: neighbour_list, number_density, the CALIBRATE stages,
                    whose results the terms measure (``Term.measure``)

``StepPlan.describe`` prints all three (``warpsph plan``); the engine compiles them
(warpsph.engine) and the solver replays them (warpsph.solver).
"""

from dataclasses import dataclass

from warpsph.params import ParameterError
from warpsph.terms import At

# the engine's kernels that a "core" stage may name, and how each runs
CORE_KERNELS = {"number_density": "neighbours", "state_from_n": "particles"}
# the solver's own steps of a plan (no model kernel): what each does
HOST_STEPS = {"migrate": ("particles to the rank that owns them",),
              "neighbour_list": ("sort into cell order", "Verlet list")}
FIRST_HALF = ("kick", "drift", "flag_moved")  # the first half's own updates (kernels.integrate, warpsph.engine)
SECOND_HALF = ("closing_kick",)


@dataclass(frozen=True)
class TermStage:
    """A term's stage (warpsph.terms.Stage) with the name of its term."""

    term: str
    stage: object

    @property
    def label(self) -> str:
        return f"{self.term}.{self.stage.name}"

    @property
    def kernel(self) -> str:
        """The name of its kernel when it runs alone: the term's, or the engine's (a "core" stage)."""
        return self.stage.hooks[0] if self.stage.kind == "core" else f"{self.term}_{self.stage.name}"

    @property
    def per_particle(self) -> bool:
        """It acts on each particle alone (it may join a per-particle kernel)."""
        st = self.stage
        return st.kind == "particles" or (st.kind == "core" and CORE_KERNELS[st.hooks[0]] == "particles")

    @property
    def neighbours(self) -> bool:
        return (CORE_KERNELS[self.stage.hooks[0]] if self.stage.kind == "core" else self.stage.kind) == "neighbours"


@dataclass(frozen=True)
class Launch:
    """One kernel of the plan: its name in the model's module, what it computes (in order), the
    fields refreshed on halo copies after it, and whether it walks the neighbours."""

    kernel: str
    does: tuple
    halo: tuple = ()
    neighbours: bool = False
    per_member: bool = False  # launched once per ensemble member (the clock), not per particle
    stage: TermStage | None = None  # the term's stage it runs alone
    host: bool = False  # one of the solver's own steps (HOST_STEPS), not a model kernel

    @classmethod
    def of_stage(cls, ts: TermStage) -> "Launch":
        return cls(ts.kernel, (ts.label,), halo=ts.stage.halo, neighbours=ts.neighbours, stage=ts)

    @classmethod
    def on_host(cls, name: str) -> "Launch":
        return cls(name, HOST_STEPS[name], host=True)


@dataclass(frozen=True)
class StepPlan:
    """A model's step (see the module docstring); ``of(model)`` makes it and checks it."""

    terms: tuple  # the terms' names in force-pass order
    force_terms: tuple  # those with hooks in the force pass
    start: tuple  # TermStage, ...: the first half's, before the kick
    drift: TermStage | None  # a term's drift in place of x += dt v
    density: tuple  # the DENSITY stages joined to the first half
    alone: tuple  # the step's stages launched alone, in the order they run
    end: tuple  # the second half's, after the closing kick
    build: tuple  # after each list build
    calibrate: tuple  # on the initial lattice
    halo_drift: tuple  # the fields refreshed on halo copies after the drift
    halo_density: tuple  # ... after the density

    @classmethod
    def of(cls, model) -> "StepPlan":
        """The plan of ``model``'s terms; a stage that cannot be placed is a ParameterError naming its term."""
        stages = []
        for t in model.terms:
            try:
                stages += [TermStage(t.name, st) for st in t.stages(model)]
            except (ValueError, AttributeError) as exc:  # a Stage's checks, or a step point At does not have
                raise ParameterError(f"term {t.name!r}: {exc}") from None
        for ts in stages:
            if ts.stage.kind == "core" and ts.stage.hooks[0] not in CORE_KERNELS:
                raise ParameterError(f"term {ts.term!r}: stage {ts.stage.name!r} names no engine kernel "
                                     f"{ts.stage.hooks[0]!r}; allowed: {', '.join(CORE_KERNELS)}")
        at = {point: [ts for ts in stages if ts.stage.at is point] for point in At}
        for point in (At.START, At.DRIFT, At.END):
            for ts in at[point]:
                if not ts.per_particle:
                    raise ParameterError(f"term {ts.term!r}: stage {ts.stage.name!r} at {point.name} must act on "
                                         "each particle alone (kind 'particles')")
        if len(at[At.DRIFT]) > 1:
            raise ParameterError(f"terms {', '.join(repr(ts.term) for ts in at[At.DRIFT])} each replace the velocity "
                                 "Verlet drift; a model may have one")
        joined = leading(at[At.DENSITY])
        hooks = {t.name: t.hooks(model) for t in model.terms}
        views = [name for name, h in hooks.items() if h.view is not None]
        if len(views) > 1:
            raise ParameterError(f"terms {', '.join(map(repr, views))} each say how a neighbour is seen; a model may "
                                 "have one")
        fields = model.fields
        return cls(terms=tuple(t.name for t in model.terms),
                   force_terms=tuple(name for name, h in hooks.items() if has_force_hooks(h)),
                   start=tuple(at[At.START]), drift=at[At.DRIFT][0] if at[At.DRIFT] else None, density=joined,
                   alone=tuple(at[At.DENSITY][len(joined):] + at[At.AFTER_DENSITY]), end=tuple(at[At.END]),
                   build=tuple(at[At.BUILD]), calibrate=tuple(at[At.CALIBRATE]),
                   halo_drift=tuple(f.name for f in fields if f.halo == "drift"),
                   halo_density=tuple(f.name for f in fields if f.halo == "density"))

    @property
    def summation(self) -> bool:
        """n by the density summation at every step (no term has a DENSITY stage)."""
        return not self.density and not any(ts.stage.at is At.DENSITY for ts in self.alone)

    @property
    def after_density(self) -> tuple:
        """The AFTER_DENSITY stages (the walls' pressure), which also follow a density summation outside a step."""
        return tuple(ts for ts in self.alone if ts.stage.at is At.AFTER_DENSITY)

    def first_half_does(self) -> tuple:
        drift = self.drift.label if self.drift else "drift"
        return (*(ts.label for ts in self.start), "kick", drift, "flag_moved", *(ts.label for ts in self.density))

    def second_half_does(self) -> tuple:
        return (*SECOND_HALF, *(ts.label for ts in self.end))

    def step(self, joined: bool = False) -> tuple:
        """The launches of one step up to the clock (``joined``: the second half of the step before
        and the first half of this one in one kernel); its second half is ``closing``."""
        first = (self.second_half_does() if joined else ()) + self.first_half_does()
        out = [Launch("joined_halves" if joined else "first_half", first,
                      halo=self.halo_drift + tuple(n for ts in self.density for n in ts.stage.halo))]
        if self.summation:
            out.append(Launch("number_density", ("n = sum_j W_ij", "rho", "P"), halo=self.halo_density,
                              neighbours=True))
        out += [Launch.of_stage(ts) for ts in self.alone]
        out += [Launch("force", self.force_terms, neighbours=True), Launch("clock", ("step += 1",), per_member=True)]
        return tuple(out)

    def closing(self) -> Launch:
        """The second half of the last step of an ``advance``, alone."""
        return Launch("second_half", self.second_half_does())

    def list_build(self) -> tuple:
        """The launches of a list build (between two steps, when a particle has moved past the trigger)."""
        return (Launch.on_host("migrate"), Launch.on_host("neighbour_list"), *map(Launch.of_stage, self.build))

    def calibration(self) -> tuple:
        """The launches of the calibration on the initial lattice; the CALIBRATE stages' results go to
        the terms' ``measure``."""
        return (Launch.on_host("neighbour_list"), Launch("number_density", ("n = sum_j W_ij", "rho", "P"),
                                                         halo=self.halo_density, neighbours=True),
                *map(Launch.of_stage, self.calibrate))

    def describe(self, title: str = "") -> str:
        """The launches of one step, of a list build and of the calibration, in the order they run, with
        what each computes and the terms in it."""
        step = (*self.step(), self.closing())
        sequences = (("one step", step), ("list build", self.list_build()),
                     ("calibration on the initial lattice", self.calibration()))
        width = max(len(k.kernel) for _, launches in sequences for k in launches)
        lines = [f"{title + ': ' if title else ''}terms {', '.join(self.terms)}"]
        for heading, launches in sequences:
            lines.append(f"{heading}:")
            for index, k in enumerate(launches, 1):
                kind = ("solver" if k.host else "neighbours" if k.neighbours else "per member" if k.per_member
                        else "particles")
                halo = f"  (halo: {', '.join(k.halo)})" if k.halo else ""
                lines.append(f"  {index}. {k.kernel:<{width}}  {kind:<10}  {', '.join(k.does)}{halo}")
            if launches is step:
                lines.append(f"  between two steps of one advance, {len(step)} and the next 1 are one kernel: "
                             "joined_halves")
        return "\n".join(lines)


def leading(stages) -> tuple:
    """``stages`` up to the first neighbour pass: they join the first half's kernel."""
    run = []
    for ts in stages:
        if not ts.per_particle:
            break
        run.append(ts)
    return tuple(run)


def has_force_hooks(hooks) -> bool:
    return any(getattr(hooks, kind) is not None for kind in ("begin", "view", "prepare", "pair", "finish", "virial"))
