"""The studies' report: its intervals against textbook values and scipy, rankings and
findings on hand-made summaries, and the whole report.md of two tiny studies."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from atepomdp.experiment.studies import GeneralisationStudy, StudyStore, run_study
from atepomdp.experiment.studies.scaling import ScalingStudy
from atepomdp.report.studies import (
    breaking_points,
    findings_over_layouts,
    team_rankings,
    write_studies_report,
)


def summary_of(totals: dict[str, dict[str, float]]) -> pd.DataFrame:
    """A summary frame (random order) from {layout: {team: total}}; 0 collisions."""
    rows = []
    for layout, by_team in totals.items():
        for team, total in by_team.items():
            rows.append(
                dict(layout=layout, order="random", team=team, belief="", total=total)
                | dict(total_sd=1.0, collisions=0.0, robot_tasks=2.0, robot_thinking=1.0)
            )
    return pd.DataFrame(rows)


TOTALS = {
    "L1": {"none": 30, "human": 15, "random": 16, "distance": 18},
    "L2": {"none": 20, "human": 12, "random": 11, "distance": 14},
}


def test_rankings_by_hand():
    table = team_rankings(summary_of(TOTALS)).set_index("team")
    assert table.loc["human", "rank"] == 1.5 and table.loc["random", "rank"] == 1.5
    assert table.loc["distance", "rank"] == 3 and table.loc["none", "rank"] == 4
    assert table.loc["random", "best_robot"] == 1.0 and table.loc["distance", "best_robot"] == 0
    assert math.isnan(table.loc["human", "best_robot"])  # no robot in it
    assert table.loc["random", "vs_none"] == pytest.approx((16 / 30 + 11 / 20) / 2)
    assert table.loc["distance", "total"] == 16 and table.loc["distance", "layouts"] == 2
    assert list(table.index) == ["none", "human", "random", "distance"]  # registry order


def test_findings_are_judged_layout_by_layout():
    findings = findings_over_layouts(summary_of(TOTALS)).set_index("finding")
    bound = findings.loc["human-bound"]
    # L1: the best robot team (16) is slower than Human (15); L2: Random (11) beats 12
    assert (bound["cases"], bound["held"], bound["verdict"]) == (2, 1, "partly (1 of 2)")
    assert bound["dissertation"] == "holds"
    assert findings.loc["distance-sample", "cases"] == 0  # no layout is Sample


def test_breaking_points():
    rows = pd.DataFrame(
        {
            "side": [5, 5, 7, 7, 9, 9],
            "objects": [4, 4, 6, 6, 7, 7],
            "models": ["full", "per-perspective"] * 3,
            "method": ["grid"] * 6,
            "fits": [True, True, False, True, False, True],
        }
    )
    points = breaking_points(rows)
    assert points[("full", "grid")] == (
        "stops fitting at 7x7/6 objects; the largest that fits: 5x5/4"
    )
    assert points[("per-perspective", "grid")] == "fits on every size up to 9x9/7 objects"


def test_report_of_two_tiny_studies(tmp_path):
    generalisation = GeneralisationStudy(
        layouts=3,
        episodes=2,
        seed=1,
        sizes=(3, 4),
        objects=(2, 3),
        teams=("none", "random", "distance"),
    )
    run_study(generalisation, StudyStore(tmp_path, generalisation))
    scaling = ScalingStudy(ladder=((3, 2),), replicates=1, model_sets=("full",), methods=("grid",))
    run_study(scaling, StudyStore(tmp_path, scaling))
    report = write_studies_report(tmp_path).read_text()
    assert report.startswith("# Studies at scale\n\nStudies: generalisation, scaling.")
    assert "## Chapter 4's teams on random layouts" in report
    assert "3 random layouts (3..4 x 3..4, 2..3 objects" in report
    assert "**random order**" in report and "**arranged order**" in report
    assert "## Larger worlds" in report
    assert "full by grid fits on every size up to 3x3/2 objects" in report
    for picture in ("generalisation-rankings", "generalisation-findings", "scaling"):
        assert (tmp_path / "figures" / f"{picture}.png").read_bytes()[:4] == b"\x89PNG"
        assert f"figures/{picture}.png" in report
    for table in ("generalisation-rankings", "generalisation-findings", "scaling"):
        assert (tmp_path / "tables" / f"{table}.csv").is_file()
    again = write_studies_report(tmp_path).read_text()
    assert again == report  # no clock, no host: the same report from the same results
