"""Declaring and validating node parameters once: type, description, range, read-only.

A node lists its parameters as :class:`ParameterSpec` and calls :func:`declare_parameters`; every
value (at start-up and on every later ``set_parameters``) is checked to be of the declared type,
finite and in range, and an invalid value is refused with a reason that names the parameter.

The type check is ours, not rclpy's: rclpy refuses a statically typed parameter of the wrong type
before any on-set callback runs, with ``Wrong parameter type, expected 'Type.DOUBLE' got
'Type.STRING'`` (no parameter name, and no callback can replace it). So the parameters are
declared with ``dynamic_typing`` (rclpy then checks no type) and the on-set callback refuses a
value whose type is not the default's: ``command_timeout_s: wrong type: must be a double, got a
string ('soon')``. The parameter keeps its value and its type.
"""

import array
import math
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter


class ParameterError(ValueError):
    """An invalid parameter value; the message starts with the parameter's name."""


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: default (its type gives the parameter type), description, bounds."""

    name: str
    default: Any
    description: str
    minimum: float | None = None
    maximum: float | None = None
    read_only: bool = False
    choices: tuple[str, ...] | None = None

    @property
    def type(self) -> Parameter.Type:
        """The parameter type: that of the default."""
        return Parameter.Type.from_parameter_value(self.default)

    def descriptor(self) -> ParameterDescriptor:
        """The descriptor to declare with: dynamic typing (:meth:`check_type` checks the type),
        the type of the default, the range and the read-only flag."""
        desc = ParameterDescriptor(description=self.description, read_only=self.read_only,
                                   dynamic_typing=True, type=self.type.value)
        if isinstance(self.default, bool) or self.minimum is None:
            pass
        elif isinstance(self.default, int):
            desc.integer_range = [IntegerRange(from_value=int(self.minimum),
                                               to_value=int(self.maximum), step=0)]
        elif isinstance(self.default, float):
            desc.floating_point_range = [FloatingPointRange(from_value=float(self.minimum),
                                                            to_value=float(self.maximum), step=0.0)]
        if self.choices:
            desc.additional_constraints = f"one of: {', '.join(self.choices)}"
        return desc

    def check_type(self, param_type: Parameter.Type, value: Any) -> None:
        """Raise :class:`ParameterError` (naming the parameter, the expected type and the type
        given) if a value of ``param_type`` is not of the declared type."""
        if param_type == self.type:
            return
        got = f"{_TYPE_NAMES.get(param_type, param_type.name.lower())}"
        reason = f"{self.name}: wrong type: must be {_TYPE_NAMES[self.type]}, got {got}"
        if param_type == Parameter.Type.NOT_SET:
            raise ParameterError(f"{reason} (a declared parameter cannot be unset)")
        hint = f"; write {float(value)!r}" if (self.type == Parameter.Type.DOUBLE
                                                and param_type == Parameter.Type.INTEGER) else ""
        shown = list(value) if isinstance(value, (list, tuple, array.array)) else value
        raise ParameterError(f"{reason} ({shown!r}){hint}")

    def check(self, value: Any) -> None:
        """Raise :class:`ParameterError` if ``value`` is not acceptable."""
        values = value if isinstance(value, (list, tuple)) else [value]
        for item in values:
            if isinstance(item, float) and not math.isfinite(item):
                raise ParameterError(f"{self.name}: must be finite, got {item}")
            if self.minimum is not None and isinstance(item, (int, float)) and not isinstance(item, bool):
                if not self.minimum <= item <= self.maximum:
                    raise ParameterError(f"{self.name}: must be in [{self.minimum:g}, "
                                         f"{self.maximum:g}], got {item}")
        if self.choices is not None and value not in self.choices:
            raise ParameterError(f"{self.name}: must be one of {', '.join(self.choices)}, got {value!r}")


_TYPE_NAMES = {
    Parameter.Type.NOT_SET: "no value",
    Parameter.Type.BOOL: "a bool",
    Parameter.Type.INTEGER: "an integer",
    Parameter.Type.DOUBLE: "a double",
    Parameter.Type.STRING: "a string",
    Parameter.Type.BYTE_ARRAY: "a byte array",
    Parameter.Type.BOOL_ARRAY: "a bool array",
    Parameter.Type.INTEGER_ARRAY: "an integer array",
    Parameter.Type.DOUBLE_ARRAY: "a double array",
    Parameter.Type.STRING_ARRAY: "a string array",
}
"""How a reason names each parameter type (``ros2 param`` calls them bool, integer, double, ...)."""


def declare_parameters(node: Node, specs: list[ParameterSpec]) -> dict[str, Any]:
    """Declare ``specs`` on ``node``, check them, and keep checking later changes.

    Returns the validated values. Raises :class:`ParameterError` on an invalid start-up value
    (the node must then refuse to start).
    """
    problem = declare_unchecked(node, specs)
    if problem is not None:
        raise ParameterError(problem)
    return checked_values(node, specs)


def declare_unchecked(node: Node, specs: list[ParameterSpec]) -> str | None:
    """Declare ``specs`` on ``node`` and keep checking later changes; the first value rclpy refused
    at declaration ('name: reason'), or None. A managed node declares in its constructor and
    checks the values in ``on_configure`` (:func:`checked_values`)."""
    by_name = {spec.name: spec for spec in specs}
    problem = None
    for spec in specs:
        try:
            node.declare_parameter(spec.name, spec.default, spec.descriptor())
        except Exception as err:  # rclpy raises several types for a value out of range
            problem = problem or f"{spec.name}: {err}"

    def on_set(params: list[Parameter]) -> SetParametersResult:
        for param in params:
            spec = by_name.get(param.name)
            if spec is None:
                continue
            try:
                spec.check_type(param.type_, param.value)
                spec.check(param.value)
            except ParameterError as err:
                # rclpy has already written the refused value's type into the stored descriptor
                # (dynamic typing); the parameter keeps the declared one
                node.describe_parameter(param.name).type = spec.type.value
                return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return problem


def checked_values(node: Node, specs: list[ParameterSpec]) -> dict[str, Any]:
    """The current values of ``specs`` on ``node``, each checked (type, finite, range, choices);
    :class:`ParameterError` naming the first invalid one. A parameter that could not be declared
    is reported as missing."""
    values: dict[str, Any] = {}
    for spec in specs:
        if not node.has_parameter(spec.name):
            raise ParameterError(f"{spec.name}: not declared (its value was refused at start-up)")
        param = node.get_parameter(spec.name)
        spec.check_type(param.type_, param.value)  # e.g. a parameter file's `5` for a double
        spec.check(param.value)
        values[spec.name] = param.value
    return values
