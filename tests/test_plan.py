"""The step plan (warpsph.plan): a stage at a mistyped step point, a missing requirement and a
declared conflict each fail when the model is made, naming the terms; the printed plan of a
scenario lists the kernels that a step, a list build and the calibration launch, in the order they
launch them."""

from dataclasses import dataclass
import re
from typing import Any

import pytest
import warp as wp

from warpsph.cli import main
from warpsph.model import Model
from warpsph.params import ParameterError, resolve
from warpsph.run import solver_for
from warpsph.scenarios import get_scenario
from warpsph.terms import At, Stage, Term, register


@wp.func
def nothing(i: int, particles: Any, constants: Any, control: Any):  # a stage that does nothing
    pass


def box_model():
    box = get_scenario("box")
    return box.setup(resolve(box.params, {"n_side": 8})).model


@register
@dataclass(frozen=True)
class MisplacedByName(Term):
    """A stage whose step point is a string, and a mistyped one."""

    name = "misplaced_by_name"

    def stages(self, model) -> tuple:
        return (Stage("after_density", "nothing", "particles", (nothing,)),)


@register
@dataclass(frozen=True)
class MisplacedByMember(Term):
    """A stage at a step point the enumeration does not have."""

    name = "misplaced_by_member"

    def stages(self, model) -> tuple:
        return (Stage(At.AFTER_DENSTY, "nothing", "particles", (nothing,)),)


@register
@dataclass(frozen=True)
class Needy(Term):
    name = "needy"
    requires = ("body_force",)


@register
@dataclass(frozen=True)
class Quarrelsome(Term):
    name = "quarrelsome"
    conflicts = {"viscosity": "it stands in for the viscosity"}


@pytest.mark.parametrize("term, message", [
    (MisplacedByName(), r"term 'misplaced_by_name': stage 'nothing': at = 'after_density' is not a step point; "
                        r"allowed: At.START, At.DRIFT, At.DENSITY, At.AFTER_DENSITY"),
    (MisplacedByMember(), r"term 'misplaced_by_member': .*AFTER_DENSTY"),
    (Needy(), r"term 'needy' needs the term 'body_force', which the model does not list"),
    (Quarrelsome(), r"terms 'quarrelsome' and 'viscosity' cannot run together: it stands in for the viscosity"),
])
def test_a_bad_step_point_a_missing_requirement_and_a_conflict_fail_when_the_model_is_made(term, message):
    model = box_model()
    with pytest.raises(ParameterError, match=message):
        Model(fluid=model.fluid, terms=model.terms + (term,))


def test_a_stage_that_acts_on_neighbours_cannot_stand_in_for_the_drift():
    @register
    @dataclass(frozen=True)
    class NeighbourDrift(Term):
        name = "neighbour_drift"

        def stages(self, model) -> tuple:
            return (Stage(At.DRIFT, "drift", "neighbours", ()),)

    model = box_model()
    with pytest.raises(ParameterError, match=r"term 'neighbour_drift': stage 'drift' at DRIFT must act on each "
                                             r"particle alone"):
        Model(fluid=model.fluid, terms=model.terms + (NeighbourDrift(),))


class Launches:
    """The names of the model's kernels launched, in order (recorded launches replayed among them)."""

    def __init__(self, monkeypatch):
        self.names = []
        launch, replay = wp.launch, wp.Launch.launch

        def record(kernel):
            if kernel.module.name.startswith("warpsph_model_"):
                self.names.append(kernel.key)

        def launched(kernel, *args, **kwargs):
            if not kwargs.get("record_cmd"):
                record(kernel)
            return launch(kernel, *args, **kwargs)

        def replayed(cmd, *args, **kwargs):
            record(cmd.kernel)
            return replay(cmd, *args, **kwargs)

        monkeypatch.setattr(wp, "launch", launched)
        monkeypatch.setattr(wp.Launch, "launch", replayed)


CASES = [("poiseuille", {"n_across": 10}),
         ("poiseuille", {"n_across": 10, "density": "continuity"}),  # a BUILD stage: n re-summed at each list build
         ("wall_drop", {"shape": "gaussian", "n_x": 32, "n_y": 16, "drop_radius": 8e-5, "kT": 1e-19, "nu": 1e-7}),
         ("taylor_green", {"n_side": 12, "method": "shifting"})]


def printed_kernels(printed: str, heading: str, solver_steps: bool = True) -> list:
    """The kernels listed under ``heading`` in a printed plan (without the solver's own steps)."""
    section = printed.split(f"\n{heading}:\n")[1].splitlines()
    names = []
    for line in section:
        found = re.match(r"  \d+\. (\w+) +(\w+)", line)
        if not found and not line.startswith("  "):
            break
        if found and (solver_steps or found.group(2) != "solver"):
            names.append(found.group(1))
    return names


@pytest.mark.parametrize("scenario, over", CASES)
def test_the_printed_plan_is_the_kernels_a_step_launches_in_order(scenario, over, capsys, monkeypatch):
    assert main(["plan", scenario, *[a for k, v in over.items() for a in ("--set", f"{k}={v}")]]) == 0
    printed = capsys.readouterr().out
    kernels = printed_kernels(printed, "one step")
    joined = re.search(r"one kernel: (\w+)$", printed, flags=re.M).group(1)
    launches = Launches(monkeypatch)
    solver, _, setup = solver_for(scenario, over, device="cpu")
    assert launches.names == printed_kernels(printed, "calibration on the initial lattice", solver_steps=False)
    launches.names.clear()
    solver.rebuild()
    assert launches.names == printed_kernels(printed, "list build", solver_steps=False)
    dt = min(setup.model.dt_limits().values())
    solver.initialise(dt)
    launches.names.clear()
    solver.advance(dt, 0, 1, time=0.0)
    one = list(launches.names)
    launches.names.clear()
    solver.advance(dt, 1, 2, time=dt)
    print(f"\n{printed}one step: {one}\ntwo steps: {launches.names}")
    assert one == kernels
    assert launches.names == kernels[:-1] + [joined] + kernels[1:]
    if scenario == "wall_drop":
        assert "random_stress" in printed and "walls_pressure" in kernels
    if scenario == "taylor_green":
        assert "shifting.drift" in printed
