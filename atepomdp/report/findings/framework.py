"""How a finding of §4.3 is tested: on cases, each judged the same way on any summary.

Each finding is a test over *cases* (a layout and order, or a team in one): it is
computed the same way from this reproduction's numbers and from the dissertation's
transcribed tables, so the report can show both side by side. A finding holds when
every case does, partly when some do, and does not hold when none does. The cost
findings use eq. 4.1's lines: completion time = total − c₀·collisions, slope =
collisions, with c₀ = 1 (the cost of the tables).

Most findings are a rule judging one (layout, order) `At` a time (and, where it compares
teams or beliefs, each of those there); `per_case` makes the rule the finding's test. A
test takes a summary frame, or the same `Summary` read once, for callers that test many
findings on one frame.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, TypeAlias

import pandas as pd

from atepomdp.ate.beliefs import BELIEFS
from atepomdp.experiment.sweep import crossing_cost
from atepomdp.simulation import teams

#: the dissertation's robot teams with their beliefs, in its column order
ROBOT_GROUPS: tuple[tuple[str, str], ...] = tuple(
    (name, belief)
    for name, belief in teams.groups("random")
    if teams.get(name).has_robot and not teams.get(name).full
)
ATE_GROUPS = tuple(group for group in ROBOT_GROUPS if teams.get(group[0]).ate)


@dataclass(frozen=True)
class Case:
    """One instance of a finding: where, whether it holds, and the numbers behind it."""

    where: str
    holds: bool
    detail: str


@dataclass(frozen=True)
class Finding:
    """A claim of §4.3 and how to test it on a summary frame (or its `Summary`)."""

    key: str
    claim: str
    test: Callable[[Summarised], list[Case]]


def verdict(cases: list[Case]) -> str:
    """`holds`, `partly (k of n)`, `does not hold`, or `not tested` when nothing applies."""
    if not cases:
        return "not tested"
    held = sum(c.holds for c in cases)
    if held == len(cases):
        return "holds"
    return "does not hold" if held == 0 else f"partly ({held} of {len(cases)})"


#: a summary frame's rows as dicts by (layout, order, team, belief): the first of each
Rows = dict[tuple[str, str, str, str], dict[str, Any]]


def summary_rows(summary: pd.DataFrame) -> Rows:
    """Each team's summary row as a dict (the first, should one repeat), read once, so a
    case looks a team up without scanning the frame."""
    columns = [str(c) for c in summary.columns]
    at = [columns.index(name) for name in ("layout", "order", "team", "belief")]
    rows: Rows = {}
    for values in summary.to_numpy(dtype=object):  # native Python values, as to_dict gives
        key = (values[at[0]], values[at[1]], values[at[2]], values[at[3]])
        rows.setdefault(key, dict(zip(columns, values, strict=True)))
    return rows


def _cases(summary: pd.DataFrame) -> list[tuple[str, str]]:
    """The (layout, order) pairs present, in first-seen order."""
    return list(dict.fromkeys(zip(summary["layout"], summary["order"], strict=True)))


@dataclass(frozen=True)
class Summary:
    """A summary frame with its team rows and (layout, order) pairs read once."""

    frame: pd.DataFrame
    rows: Rows
    cases: list[tuple[str, str]]

    @classmethod
    def of(cls, summary: Summarised) -> Summary:
        """``summary`` read once (itself when it already is)."""
        if isinstance(summary, Summary):
            return summary
        return cls(summary, summary_rows(summary), _cases(summary))


#: what a finding's test takes: a summary frame, or the same read once
Summarised: TypeAlias = "pd.DataFrame | Summary"


def _line(row: dict[str, Any]) -> tuple[float, float]:
    """Eq. 4.1's (completion time, slope) of a team from its c₀ = 1 summary."""
    return (row["total"] - row["collisions"], row["collisions"])


def _name(team: str, belief: str) -> str:
    """A short team name for the findings' details."""
    return teams.get(team).short + (f" {belief}" if belief else "")


def _robots(rows: Rows, layout: str, order: str) -> dict[str, dict[str, Any]]:
    """The robot teams run on one layout and order, by short name."""
    out = {}
    for team, belief in ROBOT_GROUPS:
        row = rows.get((layout, order, team, belief))
        if row is not None:
            out[_name(team, belief)] = row
    return out


#: one case's verdict, whether it holds and the numbers behind it; None where it does not apply
Judgement = tuple[bool, str] | None
BY_BELIEF = {belief: belief for belief in BELIEFS}  # each belief, named by itself


@dataclass(frozen=True)
class At:
    """One (layout, order) of a summary frame (its `summary_rows`), where a finding
    judges a case."""

    rows: Rows
    layout: str
    order: str

    def team(self, team: str, belief: str = "") -> dict[str, Any] | None:
        """The team's summary row here, or None when it was not run."""
        return self.rows.get((self.layout, self.order, team, belief))

    def robots(self) -> dict[str, dict[str, Any]]:
        """The robot teams run here, by short name."""
        return _robots(self.rows, self.layout, self.order)


def per_case(
    judge: Callable[..., Judgement], parts: Mapping[str, Any] | None = None
) -> Callable[[pd.DataFrame], list[Case]]:
    """A finding's test from its rule: ``judge(at)`` at every (layout, order) present, or
    ``judge(at, part)`` for each of ``parts`` (named by their keys) there, in that order."""

    def test(summary: Summarised) -> list[Case]:
        """The cases the rule applies to, judged."""
        cases = []
        read = Summary.of(summary)
        for layout, order in read.cases:
            at = At(read.rows, layout, order)
            for name, part in (parts or {"": None}).items():
                judgement = judge(at) if parts is None else judge(at, part)
                if judgement is not None:
                    where = f"{layout}/{order}" + (f" {name}" if name else "")
                    cases.append(Case(where, *judgement))
        return cases

    return test


def _overtakes(row: dict[str, Any], rival: dict[str, Any]) -> tuple[bool, float | None]:
    """Whether ``row``'s eq. 4.1 line drops below ``rival``'s at some c ≤ 10, and that c
    (None: never)."""
    c = crossing_cost(_line(row), _line(rival))
    return c is not None and c <= 10, c
