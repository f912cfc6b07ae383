"""Check, over the link, the vehicle parameters a mission relies on (``mission.params``).

Reading is always safe, so ``upload`` and the flight script read them and warn. Writing is
only done when asked (``upload --set-params``), only for rules that name a value to set, and
is verified: the vehicle's PARAM_VALUE echo, then a fresh read, must both hold the new value.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from mission_planner.errors import LinkError
from mission_planner.mission.params import ParamRequirement

__all__ = ["ParamCheck", "ParamClient", "check_parameters", "parameter_lines"]


class ParamClient(Protocol):
    """What the check needs from a link client (the pymavlink backend has it)."""

    def read_param(self, name: str) -> float | None: ...

    def set_param(self, name: str, value: float) -> float | None: ...


@dataclass(frozen=True)
class ParamCheck:
    """One requirement against the vehicle: its value (None: it did not say), and any change."""

    requirement: ParamRequirement
    value: float | None
    was: float | None = None  # the value before --set-params changed it

    @property
    def ok(self) -> bool:
        return self.value is not None and self.requirement.accepts(self.value)

    @property
    def text(self) -> str:
        r = self.requirement
        if self.value is None:
            return (
                f"could not read {r.name} from the vehicle; check it yourself: the mission needs "
                f"{r.wanted} ({r.why})"
            )
        if self.was is not None:
            return f"set {r.name} from {self.was:g} to {self.value:g} (verified by read-back)"
        if self.ok:
            return f"{r.name} = {self.value:g}: as the mission needs ({r.wanted})"
        fix = f" (upload --set-params writes {r.set_to:g})" if r.set_to is not None else ""
        return (
            f"WARNING: {r.name} = {self.value:g} on the vehicle, the mission needs {r.wanted}: "
            f"{r.why}. Set it{fix}"
        )


def check_parameters(
    client: object, requirements: Sequence[ParamRequirement], *, set_params: bool = False
) -> list[ParamCheck]:
    """Read each required parameter; with ``set_params``, set the wrong ones that have a fix.

    A client without parameter access (the MAVSDK backend) gives checks with no value.
    Raises LinkError when a write is not confirmed.
    """
    if not hasattr(client, "read_param"):
        return [ParamCheck(r, None) for r in requirements]
    reader: ParamClient = client  # type: ignore[assignment]
    out = []
    for r in requirements:
        value = reader.read_param(r.name)
        check = ParamCheck(r, value)
        if set_params and value is not None and not check.ok and r.set_to is not None:
            echoed = reader.set_param(r.name, r.set_to)
            again = reader.read_param(r.name)
            if echoed is None or again is None or not (r.accepts(echoed) and r.accepts(again)):
                raise LinkError(
                    f"the vehicle did not take {r.name} = {r.set_to:g} (it answered "
                    f"{echoed if echoed is not None else 'nothing'}, then reads "
                    f"{again if again is not None else 'nothing'})"
                )
            check = ParamCheck(r, again, was=value)
        out.append(check)
    return out


def parameter_lines(checks: Sequence[ParamCheck]) -> list[str]:
    """One line per check, for the CLI."""
    return [f"vehicle parameter: {c.text}" for c in checks]
