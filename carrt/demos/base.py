"""A demonstration: one trajectory of actions on one map instance."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Demonstration:
    env_id: str
    instance: int
    actions: tuple[int, ...]
    # who played it: "human" (recorded by keyboard) or "scripted" (the scripted tester)
    source: str = "human"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    name: str = ""
