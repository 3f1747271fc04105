"""The verdicts on reruns drawn from the episodes, against chances counted by hand."""

from __future__ import annotations

from math import comb

import pandas as pd
import pytest

from atepomdp.report.findings.rules import FINDINGS
from atepomdp.report.verdict_spread import verdict_spread

S_OVER_D = tuple(f for f in FINDINGS if f.key == "s-over-d")

# Two teams of 20 episodes each, half of total 10 and half of 12: the mean of 20 drawn is
# 10 + 2K/20 with K ~ Binomial(20, 1/2), so two such means tie with chance
# sum_k C(20, k)^2 / 4^20 = C(40, 20) / 4^20, and one is below the other with half the rest.
TIE = comb(40, 20) / 4**20
BELOW = (1 - TIE) / 2


def _episodes(team: str, totals: list[float]) -> list[dict]:
    """Team-level and robot rows of one ATE team on 5x5b, random order, b_partial."""
    rows = []
    for e, total in enumerate(totals):
        for mate in ("human", "robot"):
            rows.append(
                dict(
                    layout="5x5b",
                    order="random",
                    team=team,
                    belief="partial",
                    collision_cost=1,
                    episode=e,
                    teammate=mate,
                    tasks=2,
                    thinking=5,
                    acting=6,
                    warning=0,
                    total_time=total,
                    collisions=0,
                    resets=0,
                )
            )
    return rows


def _results(episodes: int = 20) -> pd.DataFrame:
    """D and S with the same totals: half 10, half 12."""
    totals = [10.0, 12.0] * (episodes // 2)
    return pd.DataFrame(_episodes("ate-d", totals) + _episodes("ate-s", totals))


def _tables(d_total: float, s_total: float, sd: float) -> pd.DataFrame:
    """The two teams' transcribed total time (mean and σ), no collisions, and the robot's
    tasks and thinking as ours."""
    rows = []
    for team, total in (("ate-d", d_total), ("ate-s", s_total)):
        for teammate, metric, mean, spread in (
            ("", "total_time", total, sd),
            ("", "collisions", 0.0, 0.0),
            ("robot", "tasks", 2.0, 0.0),
            ("robot", "thinking", 5.0, 0.0),
        ):
            for statistic, value in (("mean", mean), ("sd", spread)):
                rows.append(
                    dict(
                        table="Table 4.4",
                        layout="5x5b",
                        order="random",
                        team=team,
                        belief="partial",
                        teammate=teammate,
                        metric=metric,
                        statistic=statistic,
                        value=value,
                        source_line=0,
                    )
                )
    return pd.DataFrame(rows)


def test_reruns_of_equal_teams_split_as_the_binomial_says() -> None:
    """Our D and S have equal totals, so S is below D in about BELOW of the reruns; the
    dissertation's S is 2 below its D with σ 1, so its numbers give its verdict always."""
    spread = verdict_spread(_results(), _tables(12, 10, 1.0), draws=400, findings=S_OVER_D)
    (finding,) = spread.findings
    assert (finding.ours, finding.theirs) == ("does not hold", "holds")
    assert finding.ours_theirs == pytest.approx(BELOW, abs=0.08)  # 3 SE at 400 reruns
    assert finding.ours_again == pytest.approx(1 - BELOW, abs=0.08)
    # moved to 11 / 13 against 9 / 11: S is below D unless all of S's 20 are 11 and D's 11
    assert finding.faithful > 0.97
    assert spread.faithful_matches.mean() == pytest.approx(finding.faithful)
    assert spread.ours_matches.mean() == pytest.approx(finding.ours_theirs)


def test_a_faithful_rerun_draws_the_dissertations_twenty_episodes() -> None:
    """Our S: 190 episodes of total 10 and 10 of 30 (mean 11), our D always 11, and the
    dissertation's the same means and σ. With J of the n drawn a 30, S's mean is
    10 + 20 J / n: below D's when J = 0 for the faithful reruns (n = 20, chance 0.95^20,
    36%), when J < 10 for ours (n = 200, J ~ Binomial(200, 0.05), 46%)."""
    s_totals = [10.0] * 190 + [30.0] * 10
    results = pd.DataFrame(_episodes("ate-d", [11.0] * 200) + _episodes("ate-s", s_totals))
    tables = _tables(11, 11, 0.0)
    s_sd = (tables["team"] == "ate-s") & (tables["statistic"] == "sd")
    tables.loc[s_sd & (tables["metric"] == "total_time"), "value"] = 19**0.5
    spread = verdict_spread(results, tables, draws=400, findings=S_OVER_D)
    (finding,) = spread.findings
    assert (finding.ours, finding.theirs) == ("does not hold", "does not hold")
    assert finding.faithful == pytest.approx(1 - 0.95**20, abs=0.08)
    # one case, two verdicts: two faithful reruns agree with chance p² + (1 − p)²
    p = finding.faithful
    assert spread.faithful_pairs == pytest.approx(p**2 + (1 - p) ** 2)
    at_least_ten = 1 - sum(comb(200, j) * 0.05**j * 0.95 ** (200 - j) for j in range(10))
    assert finding.ours_theirs == pytest.approx(at_least_ten, abs=0.08)


def test_a_dissertation_sigma_of_zero_leaves_no_spread() -> None:
    """σ 0 in the tables: every faithful rerun is the dissertation's numbers exactly."""
    spread = verdict_spread(_results(), _tables(12, 10, 0.0), draws=50, findings=S_OVER_D)
    assert spread.findings[0].faithful == 1.0


def test_the_same_seed_gives_the_same_spread() -> None:
    """Seeded: two runs agree in every number."""
    a = verdict_spread(_results(), _tables(12, 10, 1.0), draws=30, seed=3, findings=S_OVER_D)
    b = verdict_spread(_results(), _tables(12, 10, 1.0), draws=30, seed=3, findings=S_OVER_D)
    assert a.findings == b.findings
    assert (a.ours_matches == b.ours_matches).all()
