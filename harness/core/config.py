"""Base class of every campaign-file section: unknown keys, non-finite numbers and
``true``/``false`` where a number belongs are refused."""

from __future__ import annotations

import collections.abc
import functools
import types
import typing
from collections.abc import Callable
from typing import Any, ClassVar

from pydantic import (
    BaseModel,
    ConfigDict,
    SerializerFunctionWrapHandler,
    ValidationError,
    model_serializer,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError


class Section(BaseModel):
    """A validated part of a campaign file.

    ``added_fields`` names fields added after a campaign format was in use; only an
    ``EvolvingSection`` may have them (checked when the class is made).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_default=True)
    added_fields: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def __pydantic_init_subclass__(cls, **kwargs: Any) -> None:
        super().__pydantic_init_subclass__(**kwargs)
        if cls.added_fields and not issubclass(cls, EvolvingSection):
            raise TypeError(f"{cls.__name__} has added_fields: make it an EvolvingSection")

    def key(self, exclude: frozenset[str] = frozenset()) -> tuple:
        """A hashable value equal for sections with equal contents (for grouping runs),
        the fields ``exclude`` names left out: ``(name, value)`` per field, nested
        sections by their own key, lists as tuples, mappings sorted. Read from the
        fields, not from ``model_dump`` (builders ask it of every run)."""
        return tuple(
            (name, _frozen(getattr(self, name)))
            for name in _field_names(type(self))
            if name not in exclude
        )

    @model_validator(mode="before")
    @classmethod
    def _no_bool_numbers(cls, data: Any) -> Any:
        """``duration_s: true`` is a mistake, not 1 s (pydantic reads a bool as 0 or 1):
        refused wherever a field's type takes a number and no bool, also inside its
        lists, tuples, mappings and unions (``gamma_x: [1, true]``, ``derivatives:
        {Cmq: true}``). Nested sections check their own fields."""
        if isinstance(data, dict) and _holds_bool(data):
            for name, field in cls.model_fields.items():
                if name in data:
                    where = _bool_for_number(field.annotation, data[name])
                    if where is not None:
                        value = str(_at(data[name], where)).lower()
                        raise located((name, *where), f"a number is needed, got {value}")
        return data


class EvolvingSection(Section):
    """A section with fields added after a campaign format was in use (``added_fields``):
    while they hold their default they are left out of the section's serialised form, so
    the canonical JSON of older runs, and with it their run ids, stay as they were.

    Only these sections serialise through Python (the other sections' dumps stay in
    pydantic's own serializer: a campaign dumps every run's spec several times).
    """

    @model_serializer(mode="wrap")
    def _omit_added_defaults(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data = handler(self)
        for name in self.added_fields:
            field = type(self).__pydantic_fields__[name]  # not model_fields: a slow property
            if name in data and getattr(self, name) == field.default:
                del data[name]
        return data


def _holds_bool(value: Any) -> bool:
    """Whether a bool is anywhere in ``value`` (its lists, tuples and mappings): most
    sections have none, and then there is nothing for ``_no_bool_numbers`` to refuse."""
    if isinstance(value, bool):
        return True
    if isinstance(value, dict):
        return any(_holds_bool(v) for v in value.values())
    if isinstance(value, list | tuple):
        return any(_holds_bool(v) for v in value)
    return False


@functools.cache
def _field_names(cls: type[Section]) -> tuple[str, ...]:
    return tuple(cls.model_fields)


_LEAVES = frozenset({str, float, int, bool, type(None)})


def _frozen(value: Any) -> Any:
    kind = type(value)
    if kind in _LEAVES:
        return value
    if kind is list or kind is tuple:  # holds: a list of pairs
        return tuple([v if type(v) in _LEAVES else _frozen(v) for v in value])
    if isinstance(value, Section):
        return value.key()
    if isinstance(value, BaseModel):
        return _frozen(value.model_dump())
    if isinstance(value, dict):
        return tuple(sorted((k, _frozen(v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(_frozen(v) for v in value)
    return value


SEQUENCES = (list, tuple, set, frozenset, collections.abc.Sequence)
MAPPINGS = (dict, collections.abc.Mapping)


def _bool_for_number(annotation: Any, value: Any) -> tuple[str | int, ...] | None:
    """Where inside ``value`` a bool stands for a number that ``annotation`` wants (a
    path relative to ``value``), or None."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        return _bool_for_number(args[0], value)
    if origin in (typing.Union, types.UnionType):
        if isinstance(value, bool) and any(_takes_bool(m) for m in args):
            return None
        found = (_bool_for_number(m, value) for m in args if _fits(m, value))
        return next((w for w in found if w is not None), None)
    if isinstance(value, bool):
        return () if annotation in (float, int) else None
    if origin in SEQUENCES and isinstance(value, list | tuple):
        for i, item in enumerate(value):
            member = args[min(i, len(args) - 1)] if args else Any
            if member is Ellipsis:  # tuple[float, ...]
                member = args[0]
            where = _bool_for_number(member, item)
            if where is not None:
                return (i, *where)
    if origin in MAPPINGS and isinstance(value, dict) and args:
        for key, item in value.items():
            where = _bool_for_number(args[-1], item)
            if where is not None:
                return (key, *where)
    return None


def _takes_bool(annotation: Any) -> bool:
    """Whether a bool is a legal value of ``annotation`` itself (``bool``, ``Any`` or a
    ``Literal`` of ``True``/``False``)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _takes_bool(typing.get_args(annotation)[0])
    if origin is typing.Literal:
        return any(isinstance(a, bool) for a in typing.get_args(annotation))
    return annotation in (bool, Any)


def _fits(annotation: Any, value: Any) -> bool:
    """Whether ``value`` has the shape of a union member: a list for a sequence type, a
    mapping for a mapping type, a scalar for anything else."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _fits(typing.get_args(annotation)[0], value)
    if origin in SEQUENCES:
        return isinstance(value, list | tuple)
    if origin in MAPPINGS:
        return isinstance(value, dict)
    return not isinstance(value, list | tuple | dict)


def _at(value: Any, where: tuple[str | int, ...]) -> Any:
    for part in where:
        value = value[part]
    return value


def located(loc: tuple[str | int, ...], message: str) -> ValidationError:
    """A validation error at ``loc`` (relative to the model that raises it) with
    ``message``: raised inside a validator, it names the exact key, not the section."""
    detail = InitErrorDetails(type=PydanticCustomError("value_error", message), loc=loc, input=None)
    return ValidationError.from_exception_data("validation", [detail])


def kind_of(default: str) -> Callable[[Any], str]:
    """Discriminator for a section chosen by its ``kind`` key, with a default kind."""

    def pick(value: Any) -> str:
        if isinstance(value, dict):
            return value.get("kind", default)
        return getattr(value, "kind", default)

    return pick
