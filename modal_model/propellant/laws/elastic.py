"""The elastic propellant: G0 at every frequency, no loss (the report's first assumption), a lower bound on
the propellant's stiffness."""

from __future__ import annotations

from dataclasses import dataclass

from .base import PropellantLaw
from .registry import register


@register
@dataclass(frozen=True)
class Elastic(PropellantLaw):
    name = "elastic"
    rank = 0
    label = "elastic (G0)"
    color = "tab:red"
