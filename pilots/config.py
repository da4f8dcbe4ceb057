"""The campaign's ``pilot:`` section: model name, gain, delay and coefficients."""

from __future__ import annotations

import difflib
from typing import Any

from pydantic import Field, ValidationError, ValidationInfo, field_validator, model_validator

from harness.core.config import EvolvingSection, located
from pilots.base import PilotModel
from pilots.registry import pilot_model


class PilotConfig(EvolvingSection):
    """``pilot:``: model name, gain K, delay and the model's own coefficients."""

    model: str = "tustin"
    gain: float = Field(1.0, gt=0)
    delay_s: float = Field(0.3, ge=0)
    params: dict[str, Any] = Field(default_factory=dict)
    added_fields = ("gain_kcrit_factor",)

    gain_onset_factor: float | None = Field(
        None,
        gt=0,
        description="fly at this multiple of the PIO onset gain found on the scenario "
        "without its sweep values (resolved before the campaign runs; gain is then ignored)",
    )
    gain_kcrit_factor: float | None = Field(
        None,
        gt=0,
        description="fly at this multiple of k_crit, the gain at which the run's linear "
        "pilot-vehicle loop is neutrally stable (resolved before the run; gain is then "
        "ignored)",
    )

    @model_validator(mode="after")
    def _one_factor(self) -> PilotConfig:
        if self.gain_onset_factor is not None and self.gain_kcrit_factor is not None:
            raise located(("gain_kcrit_factor",),
                          "set gain_onset_factor or gain_kcrit_factor, not both")  # fmt: skip
        return self

    @field_validator("model")
    @classmethod
    def _known_model(cls, name: str) -> str:
        pilot_model(name)  # raises with the nearest name
        return name

    @field_validator("params")
    @classmethod
    def _params(cls, params: dict[str, Any], info: ValidationInfo) -> dict[str, Any]:
        """The model's coefficients; an error names ``params.<name>`` (``model`` is
        validated first; when it is unknown, that is the error reported)."""
        if "model" not in info.data:
            return params
        coefficients = pilot_model(info.data["model"])
        try:
            return coefficients.model_validate(params).model_dump()
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = tuple(err["loc"])
            if err["type"] == "extra_forbidden":
                allowed = list(coefficients.model_fields)
                near = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
                hint = f" (did you mean {near[0]!r}?)" if near else ""
                what = f"unknown parameter {loc[-1]!r} of pilot model {info.data['model']!r}"
                raise located(loc, f"{what}{hint}; allowed: {', '.join(allowed)}") from None
            shown = "input" in err and err["type"] not in ("value_error", "assertion_error")
            got = f" (got {err['input']!r})" if shown else ""  # a value error says it already
            raise located(loc, f"{err['msg'].removeprefix('Value error, ')}{got}") from None

    def coefficients(self) -> PilotModel:
        """The model with its coefficients (validated)."""
        return pilot_model(self.model).model_validate(self.params)
