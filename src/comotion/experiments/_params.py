"""Typed experiment parameters: frozen dataclasses whose field types drive ``--set`` parsing.

An experiment declares its parameters as a frozen dataclass; every numeric field bounds its
values with :func:`param`, physically (a lower and an upper bound, and the unit they are in), so
that ``--set`` refuses a value no experiment could mean and a criterion never meets an input
that makes it vacuous. Every float parameter must be finite unless its field says otherwise.
"""

from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .._errors import InvalidInputError, UnknownNameError

__all__ = ["Bounds", "param", "params_as_dict", "with_overrides"]


@dataclass(frozen=True)
class Bounds:
    """Allowed values of a numeric parameter (``None``: no bound on that side)."""

    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    finite: bool = True
    unit: str = ""

    def admits(self, value: float) -> bool:
        """Whether ``value`` lies within these bounds."""
        if self.finite and not math.isfinite(value):
            return False
        return not (
            (self.ge is not None and not value >= self.ge)
            or (self.gt is not None and not value > self.gt)
            or (self.le is not None and not value <= self.le)
            or (self.lt is not None and not value < self.lt)
        )

    @property
    def two_sided(self) -> bool:
        """Whether both a lower and an upper bound are set."""
        return (self.ge is not None or self.gt is not None) and (
            self.le is not None or self.lt is not None)

    def describe(self) -> str:
        """The bounds in words with their unit, e.g. ``"> 0 and <= 600 s"`` (``"1"``: a
        dimensionless quantity, no unit shown)."""
        parts = [f"{symbol} {limit:g}" for symbol, limit in
                 ((">=", self.ge), (">", self.gt), ("<=", self.le), ("<", self.lt))
                 if limit is not None]
        if self.finite and not self.two_sided:
            parts.append("finite")
        text = " and ".join(parts) or "any number"
        return f"{text} {self.unit}" if self.unit and self.unit != "1" else text


_FINITE = Bounds()


def param(default: Any, *, ge: float | None = None, gt: float | None = None,
          le: float | None = None, lt: float | None = None, finite: bool = True,
          unit: str = "") -> Any:
    """A dataclass field with ``default`` whose numeric values must lie within the bounds.

    ``unit`` is what the bounds are in (``"1"`` for a dimensionless quantity). A list default
    is copied for every instance. ``finite=False`` admits ``inf``.
    """
    metadata = {"bounds": Bounds(ge, gt, le, lt, finite, unit)}
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: list(default), metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def params_as_dict(params: Any) -> dict[str, Any]:
    """The fields of a params dataclass by name (as written to ``metrics.json``)."""
    return {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}


def with_overrides(experiment_id: str, params: Any, overrides: Mapping[str, Any]) -> Any:
    """``params`` with ``overrides`` (often strings from ``--set``) parsed by the field types.

    Raises
    ------
    UnknownNameError
        When an override names no parameter.
    InvalidInputError
        When a value is not of the field's type or lies outside its bounds.
    """
    fields = {f.name: f for f in dataclasses.fields(params)}
    hints = typing.get_type_hints(type(params))
    parsed = {}
    for name, value in overrides.items():
        if name not in fields:
            known = ", ".join(sorted(fields)) or "none"
            raise UnknownNameError(
                f"experiment {experiment_id} has no parameter {name!r}; its parameters: {known}")
        text = value if isinstance(value, str) else json.dumps(value)
        default = getattr(params, name)
        try:
            parsed[name] = _parse(text, hints[name])
        except (ValueError, TypeError):  # json.JSONDecodeError is a ValueError
            raise InvalidInputError(
                f"parameter {name} of {experiment_id} must be of type {_type_name(hints[name])}"
                f" (default {default!r}), got {text!r}") from None
    result = dataclasses.replace(params, **parsed)
    check_bounds(experiment_id, result)
    return result


def check_bounds(experiment_id: str, params: Any) -> None:
    """Raise InvalidInputError naming the first parameter outside its field's bounds."""
    for f in dataclasses.fields(params):
        bounds = f.metadata.get("bounds", _FINITE)
        for number in _numbers(getattr(params, f.name)):
            if not bounds.admits(number):
                raise InvalidInputError(
                    f"parameter {f.name} of {experiment_id} must be {bounds.describe()},"
                    f" got {number!r}")


def _numbers(value: Any) -> list[float]:
    """The floats and ints in ``value`` (a number or nested lists/tuples), bools excluded."""
    if isinstance(value, bool):
        return []
    if isinstance(value, (int, float)):
        return [value]
    if isinstance(value, (list, tuple)):
        return [number for item in value for number in _numbers(item)]
    return []


def _type_name(hint: Any) -> str:
    return hint.__name__ if isinstance(hint, type) else str(hint).replace("typing.", "")


def _parse(text: str, hint: Any) -> Any:
    """``text`` as a value of type ``hint``; ValueError when it is not one."""
    if hint is bool:
        lowered = text.lower()
        if lowered not in {"true", "false", "1", "0", "yes", "no"}:
            raise ValueError(text)
        return lowered in {"true", "1", "yes"}
    if hint is int:
        return int(text)
    if hint is float:
        number = float(text)
        if math.isnan(number):
            raise ValueError(text)
        return number
    if hint is str:
        return text
    return _convert(json.loads(text), hint)


def _convert(value: Any, hint: Any) -> Any:
    """A JSON value converted to ``hint`` (list[X], tuple[X, ...], dict, X | None, scalars)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        return _convert(value, next(a for a in args if a is not type(None)))
    if origin in (list, tuple) and isinstance(value, list):
        if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(item, args[0]) for item in value)
        if origin is tuple:
            if len(args) != len(value):
                raise ValueError(value)
            return tuple(_convert(item, arg) for item, arg in zip(value, args, strict=True))
        return [_convert(item, args[0]) if args else item for item in value]
    if origin is dict and isinstance(value, dict):
        return value
    if hint is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if hint is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if hint in (bool, str) and isinstance(value, hint):
        return value
    if hint is Any:
        return value
    raise ValueError(value)
