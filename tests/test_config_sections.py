"""``Section`` and ``EvolvingSection``: fields added later leave older run ids alone, and
only an evolving section may declare them."""

from __future__ import annotations

import pytest

from harness.core.config import EvolvingSection, Section


class _Later(EvolvingSection):
    first: float = 1.0
    later: float = 2.0
    added_fields = ("later",)


def test_an_added_field_at_its_default_is_left_out_of_the_dump() -> None:
    assert _Later().model_dump() == {"first": 1.0}
    assert _Later(later=3.0).model_dump_json() == '{"first":1.0,"later":3.0}'


def test_a_plain_section_with_added_fields_is_refused_when_made() -> None:
    with pytest.raises(TypeError, match="make it an EvolvingSection"):

        class _Wrong(Section):
            later: float = 2.0
            added_fields = ("later",)


def test_a_bool_is_still_refused_inside_a_nested_list() -> None:
    """The quick "no bool anywhere" exit leaves a bool deep in a section to the check."""

    class _Holds(Section):
        values: list[float]

    with pytest.raises(ValueError, match="a number is needed, got true"):
        _Holds.model_validate({"values": [1.0, True]})
    assert _Holds.model_validate({"values": [1.0, 2.0]}).values == [1.0, 2.0]
