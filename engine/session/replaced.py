"""`replaced`: a frozen model with some fields changed, validated (DESIGN §10).

Sessions, rounds and their parts are frozen; every change makes a new one. pydantic's own
`model_copy(update=...)` does not validate, so a change that would make the file unloadable
would only be caught at the next save. This is the one way the engine changes them: the
replaced fields are checked (and the model's own rules run); parts not replaced are
already-built models and are not checked again, so it stays cheap.
"""

from __future__ import annotations

from typing import Any, TypeVar

from pydantic import BaseModel

Model = TypeVar("Model", bound=BaseModel)


def replaced(model: Model, **fields: Any) -> Model:
    """A new `model` with `fields` replaced; ValueError naming a field it does not have
    (pydantic's `ValidationError`, also a ValueError, for a value it refuses)."""
    unknown = sorted(set(fields) - set(type(model).model_fields))
    if unknown:
        raise ValueError(f"{type(model).__name__} has no field {', '.join(unknown)}")
    return type(model).model_validate({**model.__dict__, **fields})
