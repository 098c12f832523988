"""Declaring and validating node parameters once: type, description, range, read-only.

A node lists its parameters as :class:`ParameterSpec` and calls :func:`declare_parameters`; every
value (at start-up and on every later ``set_parameters``) is checked to be finite and in range,
and an invalid value is refused with a reason that names the parameter.
"""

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

    def descriptor(self) -> ParameterDescriptor:
        desc = ParameterDescriptor(description=self.description, read_only=self.read_only)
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


def declare_parameters(node: Node, specs: list[ParameterSpec]) -> dict[str, Any]:
    """Declare ``specs`` on ``node``, check them, and keep checking later changes.

    Returns the validated values. Raises :class:`ParameterError` on an invalid start-up value
    (the node must then refuse to start).
    """
    by_name = {spec.name: spec for spec in specs}
    values: dict[str, Any] = {}
    for spec in specs:
        try:
            param = node.declare_parameter(spec.name, spec.default, spec.descriptor())
        except Exception as err:  # rclpy raises several types for a wrong type or range
            raise ParameterError(f"{spec.name}: {err}") from None
        spec.check(param.value)
        values[spec.name] = param.value

    def on_set(params: list[Parameter]) -> SetParametersResult:
        for param in params:
            spec = by_name.get(param.name)
            if spec is None:
                continue
            try:
                spec.check(param.value)
            except ParameterError as err:
                return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return values
