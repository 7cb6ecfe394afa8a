"""The checks of values that a type cannot express: the schema (`carrt.schema`) makes Hydra
refuse a wrong type when it composes; what reads a value checks its range, here, with one
message: the name, the value, and what it must be."""

from __future__ import annotations

from typing import Any

import numpy as np

_NEEDS = {None: "an integer", 0: "a non-negative integer", 1: "a positive integer"}


def integer(
    name: str, value: Any, minimum: int | None = None, error: type[Exception] = ValueError
) -> int:
    """`value` as an int when it is an integer (not a bool) of at least `minimum`, else `error`
    naming it."""
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)
    if not ok or (minimum is not None and value < minimum):
        need = _NEEDS.get(minimum, f"an integer >= {minimum}")
        raise error(f"{name}={value!r} is not valid: it must be {need}")
    return int(value)
