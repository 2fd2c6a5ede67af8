"""Generated from the registries (issue #41): every option of the command line that has a kind
(warpsph.options) or choices, and every numeric parameter of every scenario, given its zero,
negative, NaN, infinite and empty value where its type can be given one. What the option's kind or
the parameter's declared range refuses exits with status 2 and one line on stderr that names the
option or parameter and the value, no traceback and nothing written; what the range allows is
accepted."""

import argparse
import math

import pytest

from warpsph.cli import build_parser, main
from warpsph.options import EDGES, Kind
from warpsph.params import ParameterError, number, resolve
from warpsph.scenarios import SCENARIOS

POSITIONALS = {"run": ["box"], "render": ["RUN"], "info": ["RUN"], "validate": ["channel-convergence"]}


def refuses(kind, text: str) -> bool:
    try:
        kind(text)
    except argparse.ArgumentTypeError:
        return True
    return False


def option_cases() -> list:
    """(command, option or the name of a positional, edge value) for each edge an option refuses."""
    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    cases = []
    for command, sub in commands.items():
        for action in sub._actions:
            if isinstance(action.type, Kind):
                edges = [e for e in action.type.edges if refuses(action.type, e)]
            elif action.choices is not None:
                edges = [e for e in EDGES if e not in action.choices]
            else:
                continue
            name = action.option_strings[0] if action.option_strings else action.dest
            cases += [(command, name, edge) for edge in edges]
    return cases


def test_every_option_with_a_kind_is_tried():
    tried = {(c, o) for c, o, _ in option_cases()}
    assert {("run", "--checkpoint-every"), ("run", "--stop-step"), ("run", "--out"), ("run", "--ranks"),
            ("run", "--ensemble"), ("run", "--device"), ("run", "--search"), ("render", "--fps"), ("render", "--size"),
            ("render", "--out"), ("render", "--frames"), ("render", "run"), ("info", "run"), ("bench", "--sizes"),
            ("validate", "--work")} <= tried


def one_refusal(capsys, argv, names):
    status = main(argv)
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert status == 2 and len(lines) == 1 and "Traceback" not in out + err, (argv, status, out, err)
    assert any(n in lines[0] for n in names[1:]) and names[0] in lines[0], (names, lines[0])


@pytest.mark.parametrize("command, option, edge", option_cases(), ids=repr)
def test_option_edge_value_is_refused(tmp_path, capsys, monkeypatch, command, option, edge):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "RUN").write_text("")
    positionals = POSITIONALS.get(command, [])
    argv = [command, *positionals, option, edge] if option.startswith("-") else [command, edge]
    one_refusal(capsys, argv, [option, repr(edge)])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["RUN"]


def allowed(param, text: str) -> bool:
    """Whether ``text`` is in the declared range of ``param`` (its default's type, low, high,
    choices, infinite), independently of Param.check."""
    if not text:
        return False
    try:
        value = int(text) if isinstance(param.default, int) else float(text)
    except ValueError:
        return False
    if math.isnan(value) or math.isinf(value) and not (param.infinite and value > 0):
        return False
    if param.choices is not None:
        return value in param.choices
    low_ok = param.low is None or (value > param.low if param.low_open else value >= param.low)
    return low_ok and (param.high is None or value <= param.high)


def parameter_cases() -> list:
    return [(name, pname, edge) for name, sc in sorted(SCENARIOS.items()) for pname, p in sc.params.items()
            if number(p.default) or isinstance(p.default, tuple) for edge in EDGES]


@pytest.mark.parametrize("scenario, parameter, edge", parameter_cases(), ids=repr)
def test_parameter_edge_value(tmp_path, capsys, scenario, parameter, edge):
    param = SCENARIOS[scenario].params[parameter]
    if allowed(param, edge):
        resolve(SCENARIOS[scenario].params, {parameter: edge})
        return
    shown = [repr(edge)]
    try:
        shown.append(repr(param.parse(parameter, edge)))
    except ParameterError:
        pass
    one_refusal(capsys, ["run", scenario, "--set", f"{parameter}={edge}", "--out", str(tmp_path / "out")],
                [f"parameter {parameter!r}", *shown])
    assert not (tmp_path / "out").exists()
