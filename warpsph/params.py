"""Scenario parameters: defaults with units, parsing of ``name=value`` strings and of TOML set-up
files, range checks.

Values from the command line or a file are parsed by the type of their default (float, int,
bool, str, tuple of floats); nothing is ``eval``'d. Every check names the parameter, the value
and what is allowed, and runs before any work. A set-up file is TOML (read by the standard
library's ``tomllib``)::

    scenario = "poiseuille"
    [parameters]
    n_across = 40
    t_out = [0.0225, 0.1125]

and every run writes the TOML of its full set-up beside its output (``to_toml``).
"""

from dataclasses import dataclass
import json
import math
import numbers
import tomllib


class ParameterError(ValueError):
    """A parameter that is unknown, unparsable or out of its allowed range."""


def plain(value):
    """``value`` with numpy's scalars as Python's (an np.int64 from np.arange as an int, an
    np.float32 as a float), element by element in a tuple; anything else as it is."""
    if isinstance(value, tuple):
        return tuple(plain(v) for v in value)
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value)
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    return value


def number(value) -> bool:
    """Whether ``value`` is an int or a float (a bool is not)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


@dataclass(frozen=True)
class Param:
    """One parameter: default value, unit, meaning and allowed values."""

    default: object
    unit: str
    doc: str
    low: float | None = None  # smallest allowed value
    high: float | None = None  # largest allowed value
    low_open: bool = False  # True: value must be > low
    choices: tuple | None = None
    infinite: bool = False  # True: +inf is allowed too (a slip length: free slip)
    increasing: bool = False  # a tuple whose values rise strictly (output times)

    def allowed(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"<= {self.high:g}")
        text = " and ".join(parts) if parts else "any value"
        text = text + ", or inf" if self.infinite else text
        if isinstance(self.default, tuple):
            return f"one or more numbers, each {text}" + (", strictly increasing" if self.increasing else "")
        return text

    def parse(self, name: str, text: str):
        """Parse ``text`` into the default's type."""
        kind = type(self.default)
        try:
            if kind is bool:
                if text.lower() not in ("true", "false", "1", "0", "yes", "no"):
                    raise ValueError
                return text.lower() in ("true", "1", "yes")
            if kind is tuple:
                return tuple(float(t) for t in text.split(",") if t.strip())
            return kind(text)
        except ValueError:
            what = "comma-separated numbers" if kind is tuple else kind.__name__
            raise ParameterError(f"parameter {name!r}: cannot read {text!r} as {what}; "
                                 f"allowed: {self.allowed()}") from None

    def check(self, name: str, value):
        """A ParameterError naming ``name``, ``value`` and what is allowed, unless ``value`` is allowed."""
        values = value if isinstance(value, tuple) else (value,)
        numbers = [v for v in values if number(v)] if self.choices is None else []
        infinite = any(not (math.isfinite(v) or (self.infinite and v == math.inf)) for v in numbers)
        if self.choices is not None:
            bad = any(v not in self.choices for v in values)
        else:
            bad = (infinite or isinstance(self.default, tuple) and not values
                   or self.increasing and any(b <= a for a, b in zip(values, values[1:]))
                   or any(self.low is not None and (v <= self.low if self.low_open else v < self.low)
                          or self.high is not None and v > self.high for v in numbers))
        if bad:
            allowed = self.allowed()
            if infinite:  # inf and NaN: the reason is that they are not finite, not the bounds
                allowed = (f"{allowed}, all finite" if isinstance(self.default, tuple)
                           else "a finite number" + ("" if allowed == "any value" else f" {allowed}"))
            unit = f" [{self.unit}]" if self.unit else ""
            raise ParameterError(f"parameter {name!r} = {value!r}{unit} is not allowed: must be {allowed}")


def output_times(default: tuple) -> Param:
    """The ``t_out`` parameter: output times [s], > 0 and strictly increasing; the run ends at the last."""
    return Param(tuple(default), "s", "output times (the run ends at the last)", low=0.0, low_open=True,
                 increasing=True)


def resolve(spec: dict, overrides: dict | None = None) -> dict:
    """Defaults of ``spec`` updated by ``overrides`` (strings or values), each checked."""
    values = {name: p.default for name, p in spec.items()}
    for name, value in (overrides or {}).items():
        if name not in spec:
            raise ParameterError(f"unknown parameter {name!r}; allowed: {', '.join(sorted(spec))}")
        value = spec[name].parse(name, value) if isinstance(value, str) else plain(value)
        default = spec[name].default
        if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)  # a whole number where a float belongs (a TOML 1 for 1.0)
        elif isinstance(default, int) and not isinstance(default, bool) and isinstance(value, float):
            if not value.is_integer():
                raise ParameterError(f"parameter {name!r} = {value!r} is not allowed: must be a whole number")
            value = int(value)  # a TOML 2.0 for 2
        elif isinstance(default, (bool, str)) and not isinstance(value, type(default)):
            raise ParameterError(f"parameter {name!r} = {value!r} is not allowed: must be a "
                                 f"{type(default).__name__}, like the default {default!r}")
        if isinstance(default, tuple) and not (isinstance(value, tuple) and all(map(number, value))):
            raise ParameterError(f"parameter {name!r} = {value!r} is not allowed: must be a list of numbers, "
                                 f"like the default {list(default)!r}")
        if number(default) and not number(value):
            raise ParameterError(f"parameter {name!r} = {value!r} is not allowed: must be a number, like the "
                                 f"default {default!r}")
        values[name] = value
    for name, value in values.items():
        spec[name].check(name, value)
    return values


def parse_assignments(items) -> dict:
    """``["a=1", "b=x"]`` -> ``{"a": "1", "b": "x"}``."""
    out = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ParameterError(f"--set expects name=value, got {item!r}")
        out[name.strip()] = value.strip()
    return out


def to_json(values: dict) -> str:
    return json.dumps(values, sort_keys=True)


def read_toml(path: str) -> tuple:
    """(scenario name, parameter overrides, its [warpsph] table: where it ran and where its
    scenario is defined) of a TOML set-up file; values keep their TOML types (lists become tuples)
    and are checked like ``--set`` values by ``resolve``."""
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as exc:
        raise ParameterError(f"set-up file {path!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"set-up file {path!r} is not valid TOML: {exc}") from None
    unknown = sorted(set(data) - {"scenario", "parameters", "warpsph"})
    if unknown or not isinstance(data.get("scenario"), str) or not isinstance(data.get("parameters", {}), dict):
        raise ParameterError(f"set-up file {path!r}: expected a string 'scenario' and a table [parameters]"
                             + (f"; unknown keys: {', '.join(unknown)}" if unknown else ""))
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in data.get("parameters", {}).items()}
    for name, value in values.items():
        if isinstance(value, tuple):
            values[name] = tuple(float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else x for x in value)
    return data["scenario"], values, data.get("warpsph", {})


def toml_value(value) -> str:
    """One TOML value: str, bool, int, float (shortest exact form) or a tuple of them."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {value!r}")


def to_toml(scenario: str, values: dict, header: dict) -> str:
    """The TOML set-up of a run: the scenario, every parameter (``values``, as resolved), and a
    [warpsph] table of where it ran (``header``: version, commit, device), which a read ignores."""
    lines = [f"scenario = {toml_value(scenario)}", "", "[parameters]"]
    lines += [f"{k} = {toml_value(v)}" for k, v in sorted(values.items())]
    lines += ["", "[warpsph]"] + [f"{k} = {toml_value(v)}" for k, v in sorted(header.items())]
    return "\n".join(lines) + "\n"
