"""Typed errors shared by every package: each message names the key, the value and what is allowed."""

from __future__ import annotations


class WaiterError(ValueError):
    """Base class of legged-waiter's input errors (a ``ValueError``, so generic handlers catch it)."""


class ParameterError(WaiterError):
    """A physical or numerical parameter is out of its allowed range."""

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"{name} = {value!r} is not allowed: expected {allowed}")


class UnknownNameError(WaiterError):
    """A name (scene, robot, solver, planner, config key...) is not one of the known ones."""

    def __init__(self, kind: str, value: object, allowed: list[str] | tuple[str, ...]) -> None:
        self.kind, self.value, self.allowed = kind, value, list(allowed)
        choices = ", ".join(repr(a) for a in self.allowed) or "(none available)"
        super().__init__(f"unknown {kind} {value!r}; allowed: {choices}")


def require_positive(name: str, value: float) -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` unless it is a finite number > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a number > 0") from None
    if not (v > 0.0 and v < float("inf")):
        raise ParameterError(name, value, "a finite number > 0")
    return v
