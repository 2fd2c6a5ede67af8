"""Boundaries as plug-ins (warpsph.terms.Boundary): the engine, the solver, the run loop, the plan
and the scenario helpers name no term and no boundary; no term reads another term's parameters
but through its declared inputs; and a permeable membrane defined here, with nothing under
warpsph/, kernels/ or scenarios/ changed for it, drags the fluid that crosses it and takes the
reaction on its body."""

import ast
from dataclasses import dataclass, fields as dataclass_fields, replace
import pathlib
from typing import Any

import numpy as np
import warp as wp

import warpsph
from warpsph.engine import fluid_view
from warpsph.kernels.passes import neighbour_p, neighbour_v
from warpsph.model import Model, Phase
from warpsph.params import resolve
from warpsph.scenarios import get_scenario
from warpsph.solver import Solver
from warpsph.state import State
from warpsph.terms import BODY, SOLID_FORCE, TERMS, Boundary, Hooks, register

ROOT = pathlib.Path(warpsph.__file__).parent
GENERIC = ["engine.py", "solver.py", "run.py", "plan.py", "scenario.py"]  # the modules that must not know a term


def term_modules() -> dict:
    """module name -> names of the terms it registers (warpsph's own)."""
    out = {}
    for cls in TERMS.values():
        if cls.__module__.startswith("warpsph.terms."):
            out.setdefault(cls.__module__, set()).add(cls.name)
    return out


def test_the_engine_solver_run_loop_plan_and_scenario_helpers_name_no_term_or_boundary():
    modules = term_modules()
    names = {cls.name for cls in TERMS.values()} | {cls.__name__ for cls in TERMS.values()}
    found = []
    for file in GENERIC:
        tree = ast.parse((ROOT / file).read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in names:
                found.append((file, node.lineno, repr(node.value)))
            elif isinstance(node, ast.Attribute) and node.attr in names:
                found.append((file, node.lineno, f".{node.attr}"))
            elif isinstance(node, ast.Name) and node.id in names:
                found.append((file, node.lineno, node.id))
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("warpsph.terms."):
                found.append((file, node.lineno, f"from {node.module}"))
    assert modules and not found, found


def test_no_term_reads_another_terms_parameters_but_through_its_inputs():
    modules = term_modules()
    own = {}  # module file -> the terms whose constants it may read: its own, or (a helper) its importers'
    trees = {p.stem: ast.parse(p.read_text()) for p in (ROOT / "terms").glob("*.py")}
    for stem in trees:
        own[stem] = set(modules.get(f"warpsph.terms.{stem}", ()))
    for stem, tree in trees.items():
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("warpsph.terms."):
                helper = node.module.rsplit(".", 1)[1]
                if not modules.get(node.module):
                    own[helper] |= own[stem]
    found = []
    for stem, tree in trees.items():
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in ("term", "has"):
                found.append((stem, node.lineno, f".{node.func.attr}()"))
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Attribute)
                    and isinstance(node.value.value, ast.Name) and node.value.value.id == "m"
                    and node.value.attr in TERMS and node.value.attr not in own[stem]):
                found.append((stem, node.lineno, f"m.{node.value.attr}.{node.attr}"))
    assert not found, found
    for cls in TERMS.values():  # and every declared input names a parameter of a registered term
        for source in cls.inputs.values():
            term, parameter = source.split(".")
            assert term in TERMS and parameter in {f.name for f in dataclass_fields(TERMS[term])}, (cls.name, source)


# --- a permeable membrane, as a plug-in ------------------------------------------------------------

@wp.struct
class MembraneConstants:
    k: float  # drag rate [1/s]


@wp.func
def membrane_view(pair: Any, sums: Any, particles: Any, constants: Any):
    """A membrane particle j is seen at i's number density, with its own pressure and velocity."""
    j = pair.j
    if constants.phase_solid[particles.phase[j]] != 0:
        pair.inv_nj = sums.inv_ni
        pair.p_j = neighbour_p(particles, j)
        pair.v_ij = sums.vi - neighbour_v(particles, j)
        pair.solid = True
    else:
        pair = fluid_view(pair, sums, particles, constants)
    return pair


@wp.func
def membrane_drag(sums: Any, pair: Any, particles: Any, constants: Any, control: Any):
    # dv_i/dt += -k (v_i - V_j) W_ij / n_i over the membrane particles j within one support of i:
    # -k (v_i - V) times the membrane's share of i's kernel sum; a pair force, so its reaction is
    # the engine's minus the pair force on each fluid neighbour
    if pair.solid:
        sums.acc -= (constants.membrane.k * pair.w * sums.inv_ni) * pair.v_ij
    return sums


@dataclass(frozen=True)
class Sheet:
    name: str


@register
@dataclass(frozen=True)
class Membrane(Boundary):
    """A permeable membrane: bodies of solid particles that drag the fluid within one support."""

    name = "membrane"
    fields = (BODY, SOLID_FORCE)
    Constants = MembraneConstants

    k: float = 0.0  # [1/s]
    bodies: tuple = ()

    def dt_limits(self, model) -> dict:
        return {"membrane drag": 0.5 / self.k}

    def constants(self, model, device):
        c = MembraneConstants()
        c.k = self.k
        return c

    def hooks(self, model) -> Hooks:
        return Hooks(view=membrane_view, pair=membrane_drag)


def test_a_membrane_defined_here_drags_the_fluid_through_it_and_takes_the_reaction():
    # A periodic 2D box moving as a whole at v0 through a membrane at rest: a column of solid
    # particles at x = L/2 (a column of the lattice). After 8 steps the fluid within one support of
    # it has lost 16% of v0 (measured), the fluid beyond two supports 0.04%, by the pressure's
    # sound, which has crossed 2 dx; the force on the membrane is minus the rate of change of the
    # fluid's momentum, sum_i m_i a_i (the pair forces cancel between fluid particles), to float32
    # rounding (measured 1e-7 relative)
    box = get_scenario("box")
    p = resolve(box.params, {"n_side": 16, "nu": 0.0, "v_rms": 1e-4})
    s = box.setup(p)
    v0 = 3e-4
    x = s.particles["x"]
    middle = np.unique(x[:, 0])[8]
    sheet = x[:, 0] == middle
    fluid = replace(s.model.fluid, phases=(Phase("fluid"), Phase("membrane", solid=True)))
    dt = min(s.model.dt_limits().values())
    k = 0.1 / dt
    model = Model(fluid=fluid, terms=s.model.terms + (Membrane(k=k, bodies=(Sheet("sheet"),)),))
    assert model.boundary.name == "membrane" and "membrane" in model.plan.force_terms
    v = np.zeros_like(x)
    v[~sheet, 0] = v0
    particles = {"x": x, "v": v, "phase": sheet.astype(np.int32), "body": np.where(sheet, 0, -1)}
    solver = Solver(model=model, state=State.from_numpy(model.fields, particles, "cpu"), domain=s.domain,
                    device="cpu")
    solver.calibrate(solver.lattice_calibration())
    solver.initialise(dt)
    solver.advance(dt, 0, 8, time=0.0)  # sound crosses 2 dx: the far fluid does not yet know
    solver.acceleration()  # the forces at the present state, whose velocity is the step's end's
    state = solver.state.to_numpy(["x", "v", "a", "mass", "phase"])
    fluid_mask = state["phase"] == 0
    distance = np.abs(state["x"][:, 0] - middle)
    near = fluid_mask & (distance < model.fluid.support)
    far = fluid_mask & (distance > 2 * model.fluid.support)
    force = solver.body_forces()[0]["force"][0]
    momentum_rate = (state["mass"][fluid_mask, None] * state["a"][fluid_mask].astype(np.float64)).sum(axis=0)
    print(f"\nmembrane: v_x near {state['v'][near, 0].mean() / v0:.4f} v0, far {state['v'][far, 0].mean() / v0:.4f} v0; "
          f"force on it {force} N, fluid's momentum rate {momentum_rate} N")
    assert state["v"][near, 0].mean() < 0.99 * v0 and np.all(np.abs(state["v"][far, 0] / v0 - 1) < 1e-3)
    assert force[0] > 0 and abs(force[0] + momentum_rate[0]) < 1e-5 * force[0]
    assert np.all(state["v"][~fluid_mask] == 0.0)  # the membrane stays at rest
