"""The report's data types: a claim specification, a judged claim and a section.

A :class:`ClaimSpec` is data: the thesis's statement, the thresholds that
decide the verdict (stored next to it, not written into the code that measures)
and the ``check`` that applies them to the measured facts. Judging a spec with
facts measured from a dataset gives a :class:`Claim`: the statement, our value
as text, the verdict and its figures. A :class:`Section` is one part of the
report. Nothing here renders or computes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import pandas as pd

Facts = Mapping[str, Any]
Thresholds = Mapping[str, float]


@dataclass(frozen=True)
class Claim:
    """One thesis statement, our measured counterpart and the verdict.

    ``thresholds``: the values that decided ``agrees`` (empty for a drawn figure).
    ``mechanism``: for a ``differs`` verdict, the test or figure that measures why
    (e.g. ``"tests/test_basins.py::test_x"``); empty when the mechanism is open.
    """

    figure: str
    thesis: str
    ours: str
    agrees: bool
    why: str = ""
    images: tuple[Path, ...] = ()
    thresholds: Thresholds = field(default_factory=dict)
    mechanism: str = ""

    @property
    def status(self) -> str:
        """``agrees``, ``differs-explained`` (mechanism measured) or ``differs-unexplained``."""
        if self.agrees:
            return "agrees"
        return "differs-explained" if self.mechanism else "differs-unexplained"

    @property
    def verdict(self) -> str:
        """``agrees`` or ``differs: <why>``, the verdict line of the report."""
        return "agrees" if self.agrees else f"differs: {self.why}"

    def renamed(self, figure: str) -> Claim:
        """The same claim under another heading (e.g. a variant's)."""
        return dataclasses.replace(self, figure=figure)


@dataclass(frozen=True)
class ClaimSpec:
    """A thesis statement with the thresholds and check that decide its verdict.

    ``thresholds``: named values of the statement (e.g. ``{"t_min": 0.5}`` [s]);
    ``check(facts, thresholds) -> bool``: whether the measured facts agree;
    ``why``: the reason printed when they do not (text, or a function of the facts);
    ``mechanism``: the test or figure that measures that reason (empty: open).
    """

    figure: str
    thesis: str
    thresholds: Thresholds
    check: Callable[[Facts, Thresholds], bool]
    why: str | Callable[[Facts], str] = ""
    mechanism: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "thresholds", MappingProxyType(dict(self.thresholds)))

    def agrees(self, facts: Facts) -> bool:
        """The verdict of ``facts`` under this spec's thresholds."""
        return bool(self.check(facts, self.thresholds))

    def judge(
        self, facts: Facts, ours: str, images=(), figure: str | None = None, **statement
    ) -> Claim:
        """The claim for measured ``facts``; ``ours`` is their text, ``images`` its figures.

        ``figure`` replaces the heading; ``statement`` fills ``{name}`` fields of the thesis text.
        """
        why = self.why(facts) if callable(self.why) else self.why
        return Claim(
            figure or self.figure,
            self.thesis.format(**statement) if statement else self.thesis,
            ours,
            self.agrees(facts),
            why,
            tuple(images),
            dict(self.thresholds),  # a plain dict: a claim crosses process boundaries (pickle)
            self.mechanism,
        )


@dataclass
class Section:
    """A part of the report: a heading, its claims and its tables (title -> markdown).

    ``timings``: seconds spent on named steps (for the report's header; not rendered).
    """

    title: str
    claims: list[Claim]
    tables: dict[str, str] = field(default_factory=dict)
    intro: str = ""
    timings: dict[str, float] = field(default_factory=dict)


def frac(mask: pd.Series) -> str:
    """``"k/n"``: how many of a boolean column are true."""
    return f"{int(mask.sum())}/{len(mask)}"
