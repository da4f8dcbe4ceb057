"""Base class of every campaign-file section: unknown keys and non-finite numbers refused."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class Section(BaseModel):
    """A validated part of a campaign file."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_default=True)
