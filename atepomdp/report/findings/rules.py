"""The findings of the dissertation's §4.3 (and §4.4's conclusion), one rule each."""

from __future__ import annotations

import pandas as pd

from atepomdp.report.findings.framework import (
    ATE_GROUPS,
    BY_BELIEF,
    At,
    Case,
    Finding,
    Judgement,
    Summarised,
    Summary,
    _line,
    _name,
    _overtakes,
    per_case,
)


def f_human_bound(at: At) -> Judgement:
    """No robot team reaches Human's total time (c = 1)."""
    human, robots = at.team("human"), at.robots()
    if human is None or not robots:
        return None
    best = min(robots, key=lambda k: robots[k]["total"])
    return (
        robots[best]["total"] > human["total"],
        f"best robot team {best} {robots[best]['total']:.2f} vs Human {human['total']:.2f}",
    )


def f_random_at_zero(at: At) -> Judgement:
    """At c = 0 Random's total is within Human's σ of Human's total."""
    human, rnd = at.team("human"), at.team("random")
    if human is None or rnd is None:
        return None
    at_zero = _line(rnd)[0]
    return (
        abs(at_zero - human["total"]) <= human["total_sd"],
        f"Random(c=0) {at_zero:.2f} vs Human {human['total']:.2f} ± {human['total_sd']:.2f}",
    )


def f_random_steepest(at: At) -> Judgement:
    """Random collides the most, so its total grows fastest with c."""
    robots = at.robots()
    if "Random" not in robots or len(robots) < 2:
        return None
    worst = max(robots, key=lambda k: (robots[k]["collisions"], k == "Random"))
    return (
        worst == "Random",
        f"collisions: Random {robots['Random']['collisions']:.2f}, most: "
        f"{worst} {robots[worst]['collisions']:.2f}",
    )


def f_distance_best_on_sample(at: At) -> Judgement:
    """On Sample, Distance has the lowest total time of the robot teams (c = 1)."""
    robots = at.robots()
    if at.layout != "sample" or "Distance" not in robots:
        return None
    best = min(robots, key=lambda k: (robots[k]["total"], k != "Distance"))
    return (
        best == "Distance",
        f"Distance {robots['Distance']['total']:.2f}, best {best} {robots[best]['total']:.2f}",
    )


def f_sample_s_matches_distance(at: At) -> Judgement:
    """On Sample (random order) S b_partial matches Distance at some c within 0…10 (≈ 8.5)."""
    dist, s = at.team("distance"), at.team("ate-s", "partial")
    if (at.layout, at.order) != ("sample", "random") or dist is None or s is None:
        return None
    holds, c = _overtakes(s, dist)
    text = "never" if c is None else f"c = {c:.2f}"
    return holds, f"S partial reaches Distance at {text} (dissertation: about 8.5)"


def f_ate_beats_distance_with_cost(at: At, group: tuple[str, str]) -> Judgement:
    """Off Sample, each ATE team overtakes Distance at some c ≤ 10 (≈ 7.5 random, 1.5 arranged)."""
    dist, row = at.team("distance"), at.team(*group)
    if at.layout == "sample" or dist is None or row is None:
        return None
    holds, c = _overtakes(row, dist)
    return holds, f"beats Distance {'never' if c is None else f'above c = {c:.2f}'}"


def f_ate_d_arranged(at: At) -> Judgement:
    """In arranged order ATE-D b_partial beats Distance and Random (c = 1)."""
    d = at.team("ate-d", "partial")
    others = {k: v for k, v in at.robots().items() if k in ("Random", "Distance")}
    if at.order != "arranged" or d is None or not others:
        return None
    rival = min(others, key=lambda k: others[k]["total"])
    return (
        d["total"] < others[rival]["total"],
        f"D partial {d['total']:.2f} vs {rival} {others[rival]['total']:.2f}",
    )


def f_s_beats_d_random(at: At, belief: str) -> Judgement:
    """In random order ATE-S has a lower total time than ATE-D under the same belief."""
    d, s = at.team("ate-d", belief), at.team("ate-s", belief)
    if at.order != "random" or d is None or s is None:
        return None
    return s["total"] < d["total"], f"S {s['total']:.2f} vs D {d['total']:.2f}"


def f_ate_d_few_collisions_arranged(at: At, belief: str) -> Judgement:
    """Arranged order: ATE-D has no collisions under b_partial and < 1 under b_full."""
    d = at.team("ate-d", belief)
    if at.order != "arranged" or d is None:
        return None
    ok = d["collisions"] == 0 if belief == "partial" else d["collisions"] < 1.0
    return bool(ok), f"collisions {d['collisions']:.2f}"


def f_random_collisions_grow(summary: Summarised) -> list[Case]:
    """Random collides more on the larger grids (6x6, 7x7) than on the 5×5 ones (a case
    per order, over its layouts)."""
    read = Summary.of(summary)
    by_order: dict[str, tuple[list[float], list[float]]] = {}
    for layout, order in read.cases:
        row = read.rows.get((layout, order, "random", ""))
        large, small = by_order.setdefault(order, ([], []))
        if row is not None:
            (large if layout in ("6x6", "7x7") else small).append(float(row["collisions"]))
    cases = []
    for order, (large, small) in by_order.items():
        if not large or not small:
            continue
        big, little = sum(large) / len(large), sum(small) / len(small)
        cases.append(
            Case(
                f"{order} order",
                big > little,
                f"Random collisions 6x6/7x7 {big:.2f} vs 5×5 {little:.2f}",
            )
        )
    return cases


def f_full_less_work(at: At, team: str) -> Judgement:
    """Under b_full the ATE robot completes fewer tasks than under b_partial."""
    p, f = at.team(team, "partial"), at.team(team, "full")
    if p is None or f is None or pd.isna(p.get("robot_tasks")):
        return None
    return (
        f["robot_tasks"] < p["robot_tasks"],
        f"robot tasks {p['robot_tasks']:.2f} → {f['robot_tasks']:.2f}, thinking "
        f"{p['robot_thinking']:.2f} → {f['robot_thinking']:.2f}",
    )


def f_ate_best_at_high_cost(at: At) -> Judgement:
    """§4.4: with costly collisions (c = 10 on eq. 4.1) an ATE team is the best robot team."""
    robots = at.robots()
    if not robots:
        return None
    at10 = {k: _line(v)[0] + 10 * _line(v)[1] for k, v in robots.items()}
    best = min(at10, key=lambda k: (at10[k], k))
    return best.startswith(("D", "S")), f"best at c = 10: {best} {at10[best]:.2f}"


FINDINGS: tuple[Finding, ...] = (
    Finding(
        "human-bound",
        "None of the robot teams reaches the total time of Human.",
        per_case(f_human_bound),
    ),
    Finding(
        "random-c0",
        "With no collision cost (c = 0) Random performs like two humans.",
        per_case(f_random_at_zero),
    ),
    Finding(
        "random-steepest",
        "Random collides most, so raising c hurts it most.",
        per_case(f_random_steepest),
    ),
    Finding(
        "distance-sample",
        "On Sample, Distance outperforms all other robot teams.",
        per_case(f_distance_best_on_sample),
    ),
    Finding(
        "sample-s-distance",
        "On Sample, S (b_partial) matches Distance at c ≈ 8.5.",
        per_case(f_sample_s_matches_distance),
    ),
    Finding(
        "ate-over-distance",
        "Off Sample, Distance is outperformed by the ATE teams once c "
        "is above ≈ 7.5 (random order) or ≈ 1.5 (arranged order).",
        per_case(f_ate_beats_distance_with_cost, {_name(t, b): (t, b) for t, b in ATE_GROUPS}),
    ),
    Finding(
        "d-arranged",
        "ATE-POMDP (D) is the more effective team in arranged order.",
        per_case(f_ate_d_arranged),
    ),
    Finding(
        "s-over-d",
        "ATE-POMDP (S) outperforms ATE-POMDP (D) in random order.",
        per_case(f_s_beats_d_random, BY_BELIEF),
    ),
    Finding(
        "d-collisions",
        "ATE-POMDP (D) has no collisions under b_partial and fewer than 1 "
        "under b_full in arranged order.",
        per_case(f_ate_d_few_collisions_arranged, BY_BELIEF),
    ),
    Finding(
        "random-scaling", "Random's collisions grow as the grids grow.", f_random_collisions_grow
    ),
    Finding(
        "full-less-work",
        "Under b_full the ATE robot does less work (fewer tasks) than under b_partial.",
        per_case(f_full_less_work, {_name(t, ""): t for t in ("ate-d", "ate-s")}),
    ),
    Finding(
        "ate-high-cost",
        "With costly collisions an ATE-POMDP team is the best choice.",
        per_case(f_ate_best_at_high_cost),
    ),
)
