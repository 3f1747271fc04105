"""The findings of the dissertation's §4.3, each checked on a table of team summaries.

Each finding is a test over *cases* (a layout and order, or a team in one): it is
computed the same way from this reproduction's numbers and from the dissertation's
transcribed tables, so the report can show both side by side. A finding holds when
every case does, partly when some do, and does not hold when none does. The cost
findings use eq. 4.1's lines: completion time = total − c₀·collisions, slope =
collisions, with c₀ = 1 (the cost of the tables).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources

import pandas as pd

from atepomdp.experiment.sweep import crossing_cost, team_episodes

ROBOT_GROUPS = (
    ("random", ""),
    ("distance", ""),
    ("ate-d", "partial"),
    ("ate-s", "partial"),
    ("ate-d", "full"),
    ("ate-s", "full"),
)
ATE_GROUPS = ROBOT_GROUPS[2:]
SUMMARY_KEYS = ["layout", "order", "team", "belief"]


@dataclass(frozen=True)
class Case:
    """One instance of a finding: where, whether it holds, and the numbers behind it."""

    where: str
    holds: bool
    detail: str


@dataclass(frozen=True)
class Finding:
    """A claim of §4.3 and how to test it on a summary frame."""

    key: str
    claim: str
    test: Callable[[pd.DataFrame], list[Case]]


def verdict(cases: list[Case]) -> str:
    """`holds`, `partly (k of n)`, `does not hold`, or `not tested` when nothing applies."""
    if not cases:
        return "not tested"
    held = sum(c.holds for c in cases)
    if held == len(cases):
        return "holds"
    return "does not hold" if held == 0 else f"partly ({held} of {len(cases)})"


def summarise_results(results: pd.DataFrame) -> pd.DataFrame:
    """Per team of one experiment: mean total, collisions, σ of total, robot tasks/thinking."""
    episodes = team_episodes(results)
    summary = episodes.groupby(SUMMARY_KEYS, sort=False).agg(
        total=("total_time", "mean"),
        total_sd=("total_time", lambda s: s.std(ddof=0)),
        collisions=("collisions", "mean"),
    )
    robot = (
        results[results["teammate"] == "robot"]
        .groupby(SUMMARY_KEYS, sort=False)
        .agg(robot_tasks=("tasks", "mean"), robot_thinking=("thinking", "mean"))
    )
    return summary.join(robot).reset_index()


def load_dissertation_tables() -> pd.DataFrame:
    """The transcribed tables 4.1–4.12 (atepomdp/data/dissertation_tables.csv), long form."""
    text = resources.files("atepomdp.data").joinpath("dissertation_tables.csv")
    with resources.as_file(text) as path:
        frame = pd.read_csv(path, comment="#", dtype=str, keep_default_na=False)
    frame["value"] = pd.to_numeric(frame["value"].replace("", None))
    return frame


def summarise_dissertation(tables: pd.DataFrame) -> pd.DataFrame:
    """The dissertation's tables in the shape of `summarise_results` (N/A collisions → 0)."""
    means = tables[tables["statistic"] == "mean"]
    team = means[means["teammate"] == ""].pivot_table(
        index=SUMMARY_KEYS, columns="metric", values="value", sort=False
    )
    sds = tables[(tables["statistic"] == "sd") & (tables["metric"] == "total_time")]
    sd = sds.set_index(SUMMARY_KEYS)["value"].rename("total_sd")
    robot = means[means["teammate"] == "robot"].pivot_table(
        index=SUMMARY_KEYS, columns="metric", values="value", sort=False
    )
    out = pd.DataFrame({"total": team["total_time"], "collisions": team["collisions"].fillna(0)})
    out = out.join(sd).join(
        robot[["tasks", "thinking"]].rename(
            columns={"tasks": "robot_tasks", "thinking": "robot_thinking"}
        )
    )
    return out.reset_index()


def _get(
    summary: pd.DataFrame, layout: str, order: str, team: str, belief: str = ""
) -> dict | None:
    """One team's summary row as a dict, or None when it was not run."""
    rows = summary[
        (summary["layout"] == layout)
        & (summary["order"] == order)
        & (summary["team"] == team)
        & (summary["belief"] == belief)
    ]
    return None if rows.empty else rows.iloc[0].to_dict()


def _cases(summary: pd.DataFrame) -> list[tuple[str, str]]:
    """The (layout, order) pairs present, in first-seen order."""
    return list(dict.fromkeys(zip(summary["layout"], summary["order"], strict=True)))


def _line(row: dict) -> tuple[float, float]:
    """Eq. 4.1's (completion time, slope) of a team from its c₀ = 1 summary."""
    return (row["total"] - row["collisions"], row["collisions"])


def _name(team: str, belief: str) -> str:
    """A short team name for the findings' details."""
    return {
        "random": "Random",
        "distance": "Distance",
        "ate-d": "D",
        "ate-s": "S",
        "none": "None",
        "human": "Human",
    }[team] + (f" {belief}" if belief else "")


def _robots(summary: pd.DataFrame, layout: str, order: str) -> dict[str, dict]:
    """The robot teams run on one layout and order, by short name."""
    out = {}
    for team, belief in ROBOT_GROUPS:
        row = _get(summary, layout, order, team, belief)
        if row is not None:
            out[_name(team, belief)] = row
    return out


def f_human_bound(summary: pd.DataFrame) -> list[Case]:
    """No robot team reaches Human's total time (c = 1)."""
    cases = []
    for layout, order in _cases(summary):
        human = _get(summary, layout, order, "human")
        robots = _robots(summary, layout, order)
        if human is None or not robots:
            continue
        best = min(robots, key=lambda k: robots[k]["total"])
        gap = robots[best]["total"] - human["total"]
        cases.append(
            Case(
                f"{layout}/{order}",
                gap > 0,
                f"best robot team {best} {robots[best]['total']:.2f} vs Human {human['total']:.2f}",
            )
        )
    return cases


def f_random_at_zero(summary: pd.DataFrame) -> list[Case]:
    """At c = 0 Random's total is within Human's σ of Human's total."""
    cases = []
    for layout, order in _cases(summary):
        human, rnd = _get(summary, layout, order, "human"), _get(summary, layout, order, "random")
        if human is None or rnd is None:
            continue
        at_zero = _line(rnd)[0]
        cases.append(
            Case(
                f"{layout}/{order}",
                abs(at_zero - human["total"]) <= human["total_sd"],
                f"Random(c=0) {at_zero:.2f} vs Human {human['total']:.2f} "
                f"± {human['total_sd']:.2f}",
            )
        )
    return cases


def f_random_steepest(summary: pd.DataFrame) -> list[Case]:
    """Random collides the most, so its total grows fastest with c."""
    cases = []
    for layout, order in _cases(summary):
        robots = _robots(summary, layout, order)
        if "Random" not in robots or len(robots) < 2:
            continue
        worst = max(robots, key=lambda k: (robots[k]["collisions"], k == "Random"))
        cases.append(
            Case(
                f"{layout}/{order}",
                worst == "Random",
                f"collisions: Random {robots['Random']['collisions']:.2f}, most: "
                f"{worst} {robots[worst]['collisions']:.2f}",
            )
        )
    return cases


def f_distance_best_on_sample(summary: pd.DataFrame) -> list[Case]:
    """On Sample, Distance has the lowest total time of the robot teams (c = 1)."""
    cases = []
    for layout, order in _cases(summary):
        robots = _robots(summary, layout, order)
        if layout != "sample" or "Distance" not in robots:
            continue
        best = min(robots, key=lambda k: (robots[k]["total"], k != "Distance"))
        cases.append(
            Case(
                f"{layout}/{order}",
                best == "Distance",
                f"Distance {robots['Distance']['total']:.2f}, best {best} "
                f"{robots[best]['total']:.2f}",
            )
        )
    return cases


def f_sample_s_matches_distance(summary: pd.DataFrame) -> list[Case]:
    """On Sample (random order) S b_partial matches Distance at some c within 0…10 (≈ 8.5)."""
    cases = []
    dist = _get(summary, "sample", "random", "distance")
    s = _get(summary, "sample", "random", "ate-s", "partial")
    if dist is not None and s is not None:
        c = crossing_cost(_line(s), _line(dist))
        text = "never" if c is None else f"c = {c:.2f}"
        cases.append(
            Case(
                "sample/random",
                c is not None and c <= 10,
                f"S partial reaches Distance at {text} (dissertation: about 8.5)",
            )
        )
    return cases


def f_ate_beats_distance_with_cost(summary: pd.DataFrame) -> list[Case]:
    """Off Sample, each ATE team overtakes Distance at some c ≤ 10 (≈ 7.5 random, 1.5 arranged)."""
    cases = []
    for layout, order in _cases(summary):
        dist = _get(summary, layout, order, "distance")
        if layout == "sample" or dist is None:
            continue
        for team, belief in ATE_GROUPS:
            row = _get(summary, layout, order, team, belief)
            if row is None:
                continue
            c = crossing_cost(_line(row), _line(dist))
            text = "never" if c is None else f"above c = {c:.2f}"
            cases.append(
                Case(
                    f"{layout}/{order} {_name(team, belief)}",
                    c is not None and c <= 10,
                    f"beats Distance {text}",
                )
            )
    return cases


def f_ate_d_arranged(summary: pd.DataFrame) -> list[Case]:
    """In arranged order ATE-D b_partial beats Distance and Random (c = 1)."""
    cases = []
    for layout, order in _cases(summary):
        d = _get(summary, layout, order, "ate-d", "partial")
        others = {
            k: v for k, v in _robots(summary, layout, order).items() if k in ("Random", "Distance")
        }
        if order != "arranged" or d is None or not others:
            continue
        rival = min(others, key=lambda k: others[k]["total"])
        cases.append(
            Case(
                f"{layout}/{order}",
                d["total"] < others[rival]["total"],
                f"D partial {d['total']:.2f} vs {rival} {others[rival]['total']:.2f}",
            )
        )
    return cases


def f_s_beats_d_random(summary: pd.DataFrame) -> list[Case]:
    """In random order ATE-S has a lower total time than ATE-D under the same belief."""
    cases = []
    for layout, order in _cases(summary):
        for belief in ("partial", "full"):
            d = _get(summary, layout, order, "ate-d", belief)
            s = _get(summary, layout, order, "ate-s", belief)
            if order != "random" or d is None or s is None:
                continue
            cases.append(
                Case(
                    f"{layout}/{order} {belief}",
                    s["total"] < d["total"],
                    f"S {s['total']:.2f} vs D {d['total']:.2f}",
                )
            )
    return cases


def f_ate_d_few_collisions_arranged(summary: pd.DataFrame) -> list[Case]:
    """Arranged order: ATE-D has no collisions under b_partial and < 1 under b_full."""
    cases = []
    for layout, order in _cases(summary):
        if order != "arranged":
            continue
        for belief, limit in (("partial", 0.0), ("full", 1.0)):
            d = _get(summary, layout, order, "ate-d", belief)
            if d is None:
                continue
            ok = d["collisions"] == 0 if belief == "partial" else d["collisions"] < limit
            cases.append(
                Case(f"{layout}/{order} {belief}", bool(ok), f"collisions {d['collisions']:.2f}")
            )
    return cases


def f_random_collisions_grow(summary: pd.DataFrame) -> list[Case]:
    """Random collides more on the larger grids (6x6, 7x7) than on the 5×5 ones."""
    cases = []
    for order in dict.fromkeys(summary["order"]):
        rnd = summary[(summary["order"] == order) & (summary["team"] == "random")]
        large = rnd[rnd["layout"].isin(["6x6", "7x7"])]["collisions"]
        small = rnd[~rnd["layout"].isin(["6x6", "7x7"])]["collisions"]
        if large.empty or small.empty:
            continue
        cases.append(
            Case(
                f"{order} order",
                large.mean() > small.mean(),
                f"Random collisions 6x6/7x7 {large.mean():.2f} vs 5×5 {small.mean():.2f}",
            )
        )
    return cases


def f_full_less_work(summary: pd.DataFrame) -> list[Case]:
    """Under b_full the ATE robot completes fewer tasks than under b_partial."""
    cases = []
    for layout, order in _cases(summary):
        for team in ("ate-d", "ate-s"):
            p = _get(summary, layout, order, team, "partial")
            f = _get(summary, layout, order, team, "full")
            if p is None or f is None or pd.isna(p.get("robot_tasks")):
                continue
            cases.append(
                Case(
                    f"{layout}/{order} {_name(team, '')}",
                    f["robot_tasks"] < p["robot_tasks"],
                    f"robot tasks {p['robot_tasks']:.2f} → {f['robot_tasks']:.2f}, thinking "
                    f"{p['robot_thinking']:.2f} → {f['robot_thinking']:.2f}",
                )
            )
    return cases


def f_ate_best_at_high_cost(summary: pd.DataFrame) -> list[Case]:
    """§4.4: with costly collisions (c = 10 on eq. 4.1) an ATE team is the best robot team."""
    cases = []
    for layout, order in _cases(summary):
        robots = _robots(summary, layout, order)
        if not robots:
            continue
        at10 = {k: _line(v)[0] + 10 * _line(v)[1] for k, v in robots.items()}
        best = min(at10, key=lambda k: (at10[k], k))
        cases.append(
            Case(
                f"{layout}/{order}",
                best.startswith(("D", "S")),
                f"best at c = 10: {best} {at10[best]:.2f}",
            )
        )
    return cases


FINDINGS: tuple[Finding, ...] = (
    Finding(
        "human-bound", "None of the robot teams reaches the total time of Human.", f_human_bound
    ),
    Finding(
        "random-c0",
        "With no collision cost (c = 0) Random performs like two humans.",
        f_random_at_zero,
    ),
    Finding(
        "random-steepest", "Random collides most, so raising c hurts it most.", f_random_steepest
    ),
    Finding(
        "distance-sample",
        "On Sample, Distance outperforms all other robot teams.",
        f_distance_best_on_sample,
    ),
    Finding(
        "sample-s-distance",
        "On Sample, S (b_partial) matches Distance at c ≈ 8.5.",
        f_sample_s_matches_distance,
    ),
    Finding(
        "ate-over-distance",
        "Off Sample, Distance is outperformed by the ATE teams once c "
        "is above ≈ 7.5 (random order) or ≈ 1.5 (arranged order).",
        f_ate_beats_distance_with_cost,
    ),
    Finding(
        "d-arranged",
        "ATE-POMDP (D) is the more effective team in arranged order.",
        f_ate_d_arranged,
    ),
    Finding(
        "s-over-d", "ATE-POMDP (S) outperforms ATE-POMDP (D) in random order.", f_s_beats_d_random
    ),
    Finding(
        "d-collisions",
        "ATE-POMDP (D) has no collisions under b_partial and fewer than 1 "
        "under b_full in arranged order.",
        f_ate_d_few_collisions_arranged,
    ),
    Finding(
        "random-scaling", "Random's collisions grow as the grids grow.", f_random_collisions_grow
    ),
    Finding(
        "full-less-work",
        "Under b_full the ATE robot does less work (fewer tasks) than under b_partial.",
        f_full_less_work,
    ),
    Finding(
        "ate-high-cost",
        "With costly collisions an ATE-POMDP team is the best choice.",
        f_ate_best_at_high_cost,
    ),
)
