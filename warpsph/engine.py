"""The kernels of a model, generated from its terms and its step plan.

For each model signature (kernel, fields, terms and their options) this makes, once, in one Warp
module:

- the struct types: ``Particles`` (one array per field), ``Constants`` (the core constants and
  each term's ``Constants`` under its name), ``Control`` (the step's dt and index, the fault
  record, the list's trigger and the drift's flags of a particle past it), and the force pass's
  ``Sums`` (particle i's running sums) and ``Pair`` (one pair's quantities), each with the fields
  the terms declare;
- the kernels of the model's step plan (``Model.plan``, warpsph.plan): the density summation (n,
  then rho and P by the pressure term's equation of state), the force pass (every term's hooks in
  one loop over the neighbours), the stress (virial) pass, the velocity Verlet half steps, the
  clock, and each term's own stages launched alone. A half step is one kernel of the per-particle
  updates that the plan joins: the first (``first_half``), the second (``second_half``) and the
  two joined (``joined_halves``, the second half of one step then the first of the next, for the
  steps between two ends of ``Solver.advance``). Each reads and writes a particle's fields once.

The solver replays the plan (warpsph.solver), with the halo exchanges that several ranks need
between its kernels.
"""

from dataclasses import dataclass
from typing import Any
import hashlib

import warp as wp

from warpsph.kernels import integrate
from warpsph.kernels.arithmetic import divide
from warpsph.kernels.geometry import PeriodicBox, farther_than
from warpsph.kernels.passes import (NeighbourRecord, chain, fluid_particles, neighbour_n, neighbour_p, neighbour_pass, neighbour_v,
                                    particle_pass, sequence, solid_particles, structure)
from warpsph.kernels.philox import RoundKeys, pair_noise, round_keys, vec2u
from warpsph.kernels.smoothing import get_kernel, gradient_of, kernel_shape, kernel_value, value_of

wp.set_module_options({"enable_backward": False})  # no adjoints: faster compilation

# what the force pass keeps of particle i, and of one pair, whatever the terms
CORE_SUMS = {"i": wp.int32,
             "vi": wp.vec3,  # v_i [m/s]
             "inv_ni": float,  # 1 / n_i [m^d]
             "inv_mi": float,  # 1 / m_i [1/kg]
             "rho_i": float,  # rho_i [kg/m^d] (the compiler drops it where no term reads it)
             "phase_i": wp.int32,
             "pid_i": wp.int32,  # id of i (the pair noise's counter)
             "step": wp.int32,  # index of the step (the pair noise's counter)
             "acc": wp.vec3,  # acceleration [m/s^2]: of the pairs (pressure) in the loop; all of it at the finish
             "force": wp.vec3,  # sum of pair forces [N], divided by m_i at the end
             "virial": wp.vec3}  # diagonal of (1/2) sum_j r_ij (x) F_ij [J] (the stress pass)


@wp.struct
class PairSums:
    """What the stress pass keeps of fluid particle i, over the terms' pair forces F_ij with a virial."""

    virial: wp.vec3  # diagonal of (1/2) sum_j r_ij (x) F_ij [J]
    force: wp.vec3  # sum_j F_ij [N]
CORE_PAIR = {"j": wp.int32,
             "r_ij": wp.vec3,  # x_i - x_j, minimum image [m]
             "r": float,  # |r_ij| [m]
             "w": float,  # W_ij [1/m^d] (the compiler drops it where no term reads it)
             "grad_w": wp.vec3,  # grad W_ij at x_i [1/m^(d+1)]
             "v_ij": wp.vec3,  # v_i - v_j as i sees j [m/s]
             "inv_nj": float,  # 1 / n_j as i sees j [m^d]
             "p_j": float,  # P_j as i sees j [Pa]
             "solid": bool,  # j is a solid particle
             "xi": wp.vec4,  # pair noise: xyz momentum, w solute (zero mean, unit variance)
             "sign": float}  # +1 for the pair's lower id, -1 for the higher: xi_ji = -xi_ij
CONTROL = {"dt": wp.array(dtype=float),  # time step [s], element 0
           "step": wp.array(dtype=wp.int32),  # index of the step, element 0
           "fault": wp.array(dtype=wp.int32),  # first fault: flag, step, particle id, criterion
           "trigger": wp.array(dtype=float),  # displacement since the list build that asks for a rebuild [m], element 0
           "moved": wp.array(dtype=wp.int32)}  # per member: 1 when the drift took a particle past the trigger


@dataclass(frozen=True)
class Types:
    Particles: Any
    Constants: Any
    Control: Any
    Sums: Any
    Pair: Any


@dataclass
class Kernels:
    """A model's struct types and kernels (``stages``: each term stage with its kernel)."""

    types: Types
    density: Any
    state_from_n: Any  # rho and P from n (the continuity equation, a restart)
    force: Any
    virial: Any
    first_half: Any  # the start's stages, v += dt/2 a, x += dt v, the density's first per-particle stages
    second_half: Any  # v += dt/2 a, the end's stages (after the clock)
    joined_halves: Any  # the second half of the step before, then the first half of this one
    clock: Any
    stages: tuple  # ((warpsph.plan.TermStage, kernel), ...) of the stages launched alone; a "core" stage's is None
    solid_force: Any = None  # the fluid's force on each solid particle (models with solids)

    def named(self, name: str):
        """The kernel of a plan's launch (warpsph.plan.Launch.kernel): the engine's or a term stage's."""
        core = {"first_half": self.first_half, "second_half": self.second_half, "joined_halves": self.joined_halves,
                "number_density": self.density, "state_from_n": self.state_from_n, "force": self.force,
                "clock": self.clock}
        if name in core:
            return core[name]
        return next(k for ts, k in self.stages if ts.kernel == name)


@wp.func
def fluid_view(pair: Any, sums: Any, particles: Any, constants: Any):
    """Neighbour j as it is, a fluid particle."""
    j = pair.j
    pair.inv_nj = divide(1.0, neighbour_n(particles, j))
    pair.p_j = neighbour_p(particles, j)
    pair.v_ij = sums.vi - neighbour_v(particles, j)
    return pair


_CACHE = {}


def kernels_of(model, search: str = "lists") -> Kernels:
    """The kernels of ``model`` whose passes find neighbours by ``search`` (kernels.passes.SEARCHES),
    made at the first call for its signature, in a Warp module named by the signature's digest:
    models of other terms never share a cached binary."""
    key = (model.signature(), search)
    if key not in _CACHE:
        digest = hashlib.sha256(repr(key).encode()).hexdigest()[:16]
        _CACHE[key] = make_kernels(model, f"warpsph_model_{digest}", search)
    return _CACHE[key]


def make_types(model, hooks) -> Types:
    sums, pair = dict(CORE_SUMS), dict(CORE_PAIR)
    if model.batched:
        sums["key"] = vec2u  # Philox key of i's member's seed
    for h in hooks:
        sums.update(h.sums)
        pair.update(h.pair_fields)
    constants = {"kernel": get_kernel(model.fluid.kernel).Constants, "box": PeriodicBox,
                 "half_skin": float,  # half the Verlet skin [m]: the drift's limit
                 "axes": wp.vec3,  # 1 on the dim active axes, 0 on the others (2D: z)
                 "round_keys": RoundKeys,  # Philox round keys of the run seed's key
                 "keys": wp.array(dtype=vec2u),  # per member of a batched ensemble: Philox key of its seed
                 "member_built": wp.array(dtype=wp.int32),  # per member: 1 when a build-stage pass acts on it
                 "phase_solid": wp.array(dtype=wp.int32),  # per phase: 1 for a solid
                 "phase_rho0": wp.array(dtype=float)}  # per phase: reference density [kg/m^d]
    constants.update({t.name: t.Constants for t in model.terms if t.Constants is not None})
    particles = {f.name: wp.array(dtype=f.dtype) for f in model.fields}
    particles["near"] = wp.array(dtype=NeighbourRecord)  # x, n, v, P of each particle in one record (warpsph.state)
    return Types(Particles=structure("Particles", particles),
                 Constants=structure("Constants", constants), Control=structure("Control", CONTROL),
                 Sums=structure("Sums", sums), Pair=structure("Pair", pair))


def make_kernels(model, module: str, search: str = "lists") -> Kernels:
    """The struct types and kernels of ``model`` in the Warp module ``module`` (the functions of
    each pass made in the order below: Warp's module hash and the generated code follow it)."""
    hooks = [t.hooks(model) for t in model.terms]
    types = make_types(model, hooks)
    noise = any(t.pair_noise for t in model.terms)
    noise_of_pair, flag_moved, density_select = per_particle_functions(module, model.batched)
    chains = {kind: chain([getattr(h, kind) for h in hooks if getattr(h, kind) is not None], module=module,
                          name=f"{kind}_hooks") for kind in ("begin", "prepare", "pair", "finish", "virial")}
    views = [h.view for h in hooks if h.view is not None]  # one at most (warpsph.plan)
    force = force_functions(module, types, views[0] if views else fluid_view, noise, model.batched, chains,
                            noise_of_pair)
    virial = virial_functions(module, chains["virial"], force.pair_of)
    boundary = model.boundary  # the term of the solid bodies (warpsph.terms.Boundary), or None
    solid = solid_force_functions(module, boundary.reaction() if boundary is not None else None, force)
    density = density_functions(module, model.equation_of_state())

    def neighbours(name, select, begin, pair, finish, out_dtype=float, **options):
        return neighbour_pass(module=module, name=name, types=types, select=select, begin=begin, pair=pair,
                              finish=finish, out_dtype=out_dtype, search=search, **options)

    def particles(name, update):
        return particle_pass(module=module, name=name, types=types, update=update)

    first, second = half_steps(model.plan, flag_moved, density.state_from_n)
    stages = []
    for ts in (*model.plan.alone, *model.plan.build, *model.plan.calibrate):
        st, kernel = ts.stage, None
        if st.kind == "neighbours":
            kernel = neighbours(ts.kernel, *st.hooks, out_dtype=st.out_dtype)
        elif st.kind == "particles":
            kernel = particles(ts.kernel, st.hooks[0])
        stages.append((ts, kernel))
    # at most 64 registers: with the random stress and two phases the force pass needs 79-82 (sm_90),
    # which leaves 2-3 blocks of 256 threads per SM; at 64 it keeps the deterministic pass's 4. The
    # deterministic force pass loads its next list entry ahead; the noisy one, bound by issue, does
    # not, nor the density pass (bench/NOTES.md: the measurements)
    return Kernels(types=types,
                   density=neighbours("number_density", density_select, density.begin, density.pair, density.finish),
                   state_from_n=particles("state_from_n", density.state_from_n),
                   force=neighbours("force", fluid_particles, force.begin, force.pair, force.finish, max_registers=64,
                                    index_ahead=not noise),
                   virial=neighbours("virial", fluid_particles, force.begin, virial.pair, virial.finish,
                                     out_dtype=PairSums),
                   first_half=particles("first_half", sequence(first, module=module, name="first_half")),
                   second_half=particles("second_half", sequence(second, module=module, name="second_half")),
                   joined_halves=particles("joined_halves", sequence(second + first, module=module,
                                                                     name="joined_halves")),
                   clock=particles("clock", integrate.next_step), stages=tuple(stages),
                   solid_force=neighbours("solid_force", solid_particles, solid.begin, solid.pair, solid.finish)
                   if boundary is not None else None)


@dataclass(frozen=True)
class PassFunctions:
    """The ``begin``, ``pair`` and ``finish`` of a neighbour pass (kernels.passes.neighbour_pass)."""

    begin: Any
    pair: Any
    finish: Any
    pair_of: Any = None  # the force pass's: a pair's core quantities (j, r_ij, r, W, grad W)


def per_particle_functions(module: str, batched: bool) -> tuple:
    """(noise_of_pair, flag_moved, density_select): the pair noise, the drift's list flag and the
    density pass's selection."""

    @wp.func(module=module, name="noise_of_pair")
    def noise_of_pair(pair: Any, sums: Any, particles: Any, constants: Any):
        """The pair's noise xi_ij, shared by both particles (kernels.philox: keyed by the run seed, or
        by i's member's in a batched ensemble, and counted by the ids and the step), and its sign for
        i; a solid neighbour's pair draws it too (the fluid-solid friction's random partner)."""
        pid_j = particles.pid[pair.j]
        if wp.static(batched):
            pair.xi = pair_noise(sums.pid_i, pid_j, sums.step, 0, round_keys(sums.key))
        else:
            pair.xi = pair_noise(sums.pid_i, pid_j, sums.step, 0, constants.round_keys)
        pair.sign = wp.where(sums.pid_i < pid_j, 1.0, -1.0)
        return pair

    @wp.func(module=module, name="flag_moved")
    def flag_moved(i: int, particles: Any, constants: Any, control: Any):
        """After the drift: flag i's member when |x_i - x_built_i| (minimum image) exceeds the
        trigger (``farther_than``, as neighbours.moved_beyond), the list check of the next step's start."""
        if farther_than(particles.x[i], particles.x_built[i], control.trigger[0], constants.box):
            if wp.static(batched):
                control.moved[particles.member[i]] = 1
            else:
                control.moved[0] = 1

    @wp.func(module=module, name="density_select")
    def density_select(i: int, particles: Any, constants: Any):
        # a batched ensemble's list build re-sums n (the continuity equation) of the members rebuilt only
        if wp.static(batched):
            return fluid_particles(i, particles, constants) and constants.member_built[particles.member[i]] != 0
        return fluid_particles(i, particles, constants)

    return noise_of_pair, flag_moved, density_select


def force_functions(module: str, types, view, noise: bool, batched: bool, chains: dict, noise_of_pair) -> PassFunctions:
    """The force pass: particle i's sums, each pair seen through ``view`` with its noise and the terms'
    hooks (``chains``, by kind), and the finish that stores a_i."""
    Sums, Pair = types.Sums, types.Pair
    begins, prepares, pairs, finishes = (chains[kind] for kind in ("begin", "prepare", "pair", "finish"))

    @wp.func(module=module, name="force_begin")
    def force_begin(i: int, particles: Any, constants: Any, control: Any):
        sums = Sums()
        sums.i = i
        sums.vi = particles.v[i]
        sums.inv_ni = 1.0 / particles.n[i]
        sums.inv_mi = 1.0 / particles.mass[i]
        sums.rho_i = particles.rho[i]
        sums.phase_i = particles.phase[i]
        if wp.static(noise):
            sums.pid_i = particles.pid[i]
            sums.step = control.step[0]
            if wp.static(batched):
                sums.key = constants.keys[particles.member[i]]
        return wp.static(begins)(sums, i, particles, constants, control)

    @wp.func(module=module, name="pair_of")
    def pair_of(j: int, r_ij: wp.vec3, r: float, constants: Any):
        pair = Pair()
        pair.j = j
        pair.r_ij = r_ij
        pair.r = r
        shape = kernel_shape(r, constants.kernel)
        pair.w = value_of(shape, constants.kernel)
        pair.grad_w = gradient_of(shape, r_ij, r, constants.kernel)
        return pair

    @wp.func(module=module, name="force_pair")
    def force_pair(sums: Any, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any, control: Any):
        # seed, SPH discretization: dv_i/dt = -sum_j (T_j/n_j^2 + T_i/n_i^2) . grad W_ij / m_i, the terms' pair forces
        pair = wp.static(view)(pair_of(j, r_ij, r, constants), sums, particles, constants)
        if wp.static(noise):
            pair = noise_of_pair(pair, sums, particles, constants)
        pair = wp.static(prepares)(pair, sums, particles, constants, control)
        return wp.static(pairs)(sums, pair, particles, constants, control)

    @wp.func(module=module, name="force_finish")
    def force_finish(sums: Any, i: int, particles: Any, constants: Any, control: Any, out: Any):
        sums.acc = sums.acc + sums.force * sums.inv_mi
        sums = wp.static(finishes)(sums, i, particles, constants, control)
        particles.a[i] = sums.acc

    return PassFunctions(begin=force_begin, pair=force_pair, finish=force_finish, pair_of=pair_of)


def virial_functions(module: str, virials, pair_of) -> PassFunctions:
    """The stress pass: (1/2) sum_j r_ij (x) F_ij and sum_j F_ij over the terms' pair forces with a virial."""

    @wp.func(module=module, name="virial_pair")
    def virial_pair(sums: Any, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any, control: Any):
        # seed, slide 20 (Hardy/Irving-Kirkwood): (1/2) sum_j r_ij (x) F_ij over the pair forces between fluid particles
        if constants.phase_solid[particles.phase[j]] == 0:
            pair = fluid_view(pair_of(j, r_ij, r, constants), sums, particles, constants)
            f = wp.static(virials)(wp.vec3(0.0), pair, sums, particles, constants)
            sums.virial += 0.5 * wp.cw_mul(r_ij, f)
            sums.force += f
        return sums

    @wp.func(module=module, name="virial_finish")
    def virial_finish(sums: Any, i: int, particles: Any, constants: Any, control: Any, out: Any):
        kept = PairSums()
        kept.virial = sums.virial
        kept.force = sums.force
        out.values[i] = kept

    return PassFunctions(begin=None, pair=virial_pair, finish=virial_finish)


def solid_force_functions(module: str, reaction, force: PassFunctions) -> PassFunctions:
    """The force on each solid particle: minus the force pass's pair force on each fluid neighbour,
    and the boundary's ``reaction`` beyond it (warpsph.terms.Boundary)."""
    force_begin, force_pair = force.begin, force.pair

    @wp.func(module=module, name="solid_force_begin")
    def solid_force_begin(i: int, particles: Any, constants: Any, control: Any):
        return wp.vec3(0.0)

    @wp.func(module=module, name="solid_force_pair")
    def solid_force_pair(sums: wp.vec3, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any,
                         control: Any):
        # the force on solid particle i: minus the force pass's pair force on each fluid neighbour j from i
        if constants.phase_solid[particles.phase[j]] == 0:
            before = force_begin(j, particles, constants, control)
            f = force_pair(force_begin(j, particles, constants, control), j, i, -r_ij, r, particles, constants, control)
            # its pair forces, and the boundary's reaction beyond them (the walls: its share of j's wall
            # friction, -gamma_ij (1 + d_j / d_i) (v_j - v_ref,ij) times the cap on j's rate)
            sums -= ((f.acc - before.acc) * particles.mass[j] + (f.force - before.force)
                     + wp.static(reaction)(f, before, j, particles))
        return sums

    @wp.func(module=module, name="solid_force_finish")
    def solid_force_finish(sums: wp.vec3, i: int, particles: Any, constants: Any, control: Any, out: Any):
        particles.solid_force[i] = sums

    return PassFunctions(begin=solid_force_begin, pair=solid_force_pair, finish=solid_force_finish)


@dataclass(frozen=True)
class DensityFunctions(PassFunctions):
    state_from_n: Any = None  # rho and P from n of a fluid particle


def density_functions(module: str, state_of_n) -> DensityFunctions:
    """The density summation n_i = sum_j W_ij with rho and P by ``state_of_n``, and rho and P from n alone."""

    @wp.func(module=module, name="density_begin")
    def density_begin(i: int, particles: Any, constants: Any, control: Any):
        return kernel_value(0.0, constants.kernel)  # self

    @wp.func(module=module, name="density_pair")
    def density_pair(sums: float, i: int, j: int, r_ij: wp.vec3, r: float, particles: Any, constants: Any,
                     control: Any):
        return sums + kernel_value(r, constants.kernel)

    @wp.func(module=module, name="density_finish")
    def density_finish(sums: float, i: int, particles: Any, constants: Any, control: Any, out: Any):
        # seed, SPH discretization: n_i = sum_j W(r_i - r_j), rho_i = m_i n_i, P_i = P(rho_i)
        particles.n[i] = sums
        wp.static(state_of_n)(i, particles, constants)

    @wp.func(module=module, name="state_from_n")
    def state_from_n(i: int, particles: Any, constants: Any, control: Any):
        if constants.phase_solid[particles.phase[i]] == 0:
            wp.static(state_of_n)(i, particles, constants)

    return DensityFunctions(begin=density_begin, pair=density_pair, finish=density_finish, state_from_n=state_from_n)


def half_steps(plan, flag_moved, state_from_n) -> tuple:
    """(first, second): the per-particle updates of the plan's first and second half steps, in order."""
    core_updates = {"state_from_n": state_from_n}  # the engine's kernels that act on each particle alone

    def update_of(ts):
        """The per-particle update of a term's stage (warpsph.plan.TermStage.per_particle)."""
        st = ts.stage
        return st.hooks[0] if st.kind == "particles" else core_updates[st.hooks[0]]

    first = [update_of(ts) for ts in plan.start] + [integrate.kick, update_of(plan.drift) if plan.drift else
                                                    integrate.drift, flag_moved] \
        + [update_of(ts) for ts in plan.density]
    return first, [integrate.closing_kick] + [update_of(ts) for ts in plan.end]
