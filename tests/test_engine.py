"""The engine: a term is one module and one registration (a uniform drag, defined and registered
here, with nothing under warpsph/, kernels/ or scenarios/ changed for it); terms a model does not
list are not compiled; Warp's module hash covers every hook, so a changed hook never loads a stale
kernel from the cache; a step's per-particle updates are two kernels, and in one advance the
second joins the next step's first with the same numbers bit for bit."""

from dataclasses import dataclass, replace
from typing import Any

import h5py
import numpy as np
import pytest
import warp as wp

from warpsph.engine import kernels_of, make_kernels
from warpsph.model import Model
from warpsph.params import ParameterError, resolve
from warpsph.run import run
from warpsph.scenario import Scenario
from warpsph.scenarios import get_scenario
from warpsph.scenarios.box import setup as box_setup
from warpsph.solver import Solver
from warpsph.state import State
from warpsph.terms import Hooks, Term, register


@wp.struct
class DragConstants:
    k: float  # drag rate [1/s]


@wp.func
def uniform_drag(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    # dv_i/dt += -k v_i
    sums.acc -= constants.drag.k * sums.vi
    return sums


@register
@dataclass(frozen=True)
class Drag(Term):
    """A uniform drag -k v on every fluid particle."""

    name = "drag"
    Constants = DragConstants

    k: float = 0.0  # [1/s]

    def check(self, model):
        if not self.k > 0:
            raise ParameterError(f"parameter 'k' = {self.k!r} 1/s is not allowed: must be > 0")

    def dt_limits(self, model) -> dict:
        return {"drag": 0.5 / self.k}

    def constants(self, model, device):
        c = DragConstants()
        c.k = self.k
        return c

    def hooks(self, model) -> Hooks:
        return Hooks(finish=uniform_drag)


def test_a_term_defined_and_registered_outside_the_package_decays_the_flow_as_exp_minus_k_t(tmp_path):
    # A periodic 2D box moving as a whole at v0: viscosity and pressure exert no force on a uniform
    # motion of the lattice, so v(t) = v0 exp(-k t). Velocity Verlet with the force at the half-step
    # velocity multiplies v by 1 - k dt = exp(-k dt) (1 - (k dt)^2 / 2) per step: after k t = 1 in
    # steps of k dt = 1e-4 the relative error is 5e-5 (measured 1.25e-5, 2.5e-5, 5.0e-5 at k t =
    # 0.25, 0.5, 1), float32 rounding of 1e4 Kahan-compensated kicks ~1e-6; the tolerance 1e-4
    # fails a drag 1% too strong or too weak (0.01 at k t = 1). The velocities stay equal to float32
    # rounding of the pressure sums (measured 2.4e-6 of v0)
    box = get_scenario("box")
    v0 = 1e-5
    over = {"n_side": 8, "v_rms": v0 / 3}  # the box's expected largest speed, 3 v_rms, is v0
    dt = min(box_setup(resolve(box.params, over)).model.dt_limits().values())
    k = 1e-4 / dt

    def setup(p):
        s = box_setup(p)
        s.particles["v"][:] = 0.0
        s.particles["v"][:, 0] = v0
        return replace(s, model=Model(fluid=s.model.fluid, terms=s.model.terms + (Drag(k=k),)), dt=dt,
                       t_out=tuple(np.array([0.25, 0.5, 1.0]) / k))

    res = run(Scenario("drag_box", "a box slowed by a uniform drag", box.params, setup), over, out_dir=str(tmp_path),
              device="cpu", quiet=True, log=lambda *_: None)
    with h5py.File(res.path) as f:
        t = f["particles/all/velocity/time"][1:]
        v = f["particles/all/velocity/value"][1:, :, 0].astype(np.float64)
        assert "drag" in f["parameters"].attrs["terms"]
    error = np.abs(v.mean(axis=1) / (v0 * np.exp(-k * t)) - 1)
    print(f"\nuniform drag, k t = {k * t}: relative error {error}")
    assert np.all(error < 1e-4) and np.ptp(v, axis=1).max() < 1e-5 * v0  # and the motion stays uniform


def test_a_term_not_listed_is_not_compiled():
    box = get_scenario("box")
    model = box.setup(resolve(box.params, {"n_side": 8})).model
    types = kernels_of(model).types
    assert not hasattr(types.Constants(), "drag") and not hasattr(types.Constants(), "random_stress")
    assert {f.name for f in model.fields} == {"x", "x_carry", "v", "v_carry", "a", "mass", "phase", "pid", "x_built",
                                              "n", "rho", "p"}  # no wall, solute or continuity arrays


def test_a_step_of_the_continuity_equation_is_the_force_pass_between_two_particle_kernels():
    # v += dt/2 a, x += dt v, n += dt dn/dt and P(n) in one kernel; the force pass; the clock; v +=
    # dt/2 a and C += dt dC/dt in another, or in the next step's first: each particle's fields read
    # once per half step, or once for two
    box = get_scenario("box")
    setup = box.setup(resolve(box.params, {"dim": 2, "n_side": 8, "density": "continuity"}))
    solver = Solver(model=setup.model, state=State.from_numpy(setup.model.fields, setup.particles, "cpu"),
                    domain=setup.domain, device="cpu")
    k = solver.kernels

    def kernels(plan):
        return [cmd.kernel for cmd in plan if hasattr(cmd, "kernel")]

    assert kernels(solver.plan()) == [k.first_half, k.force, k.clock] and kernels(solver.closing()) == [k.second_half]
    assert kernels(solver.plan(joined=True)) == [k.joined_halves, k.force, k.clock]
    plan = setup.model.plan
    assert not plan.alone and not plan.summation and "p" in plan.step()[0].halo


@pytest.mark.parametrize("scenario, over", [("box", {"dim": 2, "n_side": 12}),
                                             ("concentration_box", {"n_side": 12, "kT": 4e-19})])
def test_steps_taken_in_one_advance_are_those_taken_one_at_a_time_bit_for_bit(scenario, over):
    # in one advance the second half of a step joins the next step's first half (kernels
    # joined_halves) but at the list builds (2 in the box's 100 steps) and the end; the solute's
    # Euler step and the random stress and flux ride in the joined kernel in the concentration box
    sc = get_scenario(scenario)
    setup = sc.setup(resolve(sc.params, over))
    dt = min(setup.model.dt_limits().values())
    finals, builds = [], []
    for one_advance in (True, False):
        solver = Solver(model=setup.model, state=State.from_numpy(setup.model.fields, setup.particles, "cpu"),
                        domain=setup.domain, device="cpu")
        solver.calibrate(solver.lattice_calibration(), setup.density)
        solver.initialise(dt)
        before = solver.builds
        if one_advance:
            solver.advance(dt, 0, 100)
        else:
            for step in range(100):
                solver.advance(dt, step, 1)
        builds.append(solver.builds - before)
        finals.append(solver.decomposition.gather(solver, [f.name for f in setup.model.fields]))
    assert builds[0] == builds[1] and (builds[0] > 0 or scenario != "box")
    assert all(np.array_equal(finals[0][name], finals[1][name]) for name in finals[0])


@dataclass(frozen=True)
class Variant(Term):
    """A test term whose hook differs between two instances that compile to the same signature,
    as one hook does before and after an edit of its code."""

    name = "variant"
    doubled: bool = False

    def hooks(self, model) -> Hooks:
        return Hooks(finish=double_acceleration if self.doubled else keep_acceleration)


@wp.func
def keep_acceleration(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    return sums


@wp.func
def double_acceleration(sums: Any, i: int, particles: Any, constants: Any, control: Any):
    sums.acc = 2.0 * sums.acc
    return sums


register(Variant)


def test_the_module_hash_covers_every_hook():
    # a wp.static indexed by a loop variable would be resolved only at code generation and left
    # out of the hash of a generic function: two models that differ only in a hook would then share
    # a cached binary (they did, before the hooks were chained: a cosine slab ran the gaussian's)
    box = get_scenario("box")
    model = box.setup(resolve(box.params, {"n_side": 8})).model
    hashes = []
    for doubled in (False, True):
        variant = Model(fluid=model.fluid, terms=model.terms + (Variant(doubled=doubled),))
        assert variant.signature() == Model(fluid=model.fluid, terms=model.terms + (Variant(),)).signature()
        hashes.append(make_kernels(variant, f"test_hash_{doubled}").force.module.get_module_hash())
    assert hashes[0] != hashes[1]


@pytest.mark.parametrize("terms, message", [
    (lambda m: m.terms + (Drag(k=-1.0),), r"parameter 'k' = -1.0 1/s is not allowed"),
    (lambda m: tuple(t for t in m.terms if t.name != "viscosity") + (Drag(k=1.0),) * 2, r"lists a term twice"),
])
def test_bad_term_lists_are_named(terms, message):
    box = get_scenario("box")
    model = box.setup(resolve(box.params, {"n_side": 8})).model
    with pytest.raises(ParameterError, match=message):
        Model(fluid=model.fluid, terms=terms(model))


def test_a_term_needs_what_it_requires():
    sc = get_scenario("thermal_box")
    model = sc.setup(resolve(sc.params, {})).model
    with pytest.raises(ParameterError, match=r"term 'random_stress' needs the term 'viscosity'"):
        Model(fluid=model.fluid, terms=[t for t in model.terms if t.name != "viscosity"])
