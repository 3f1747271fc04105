"""Tables, figures, findings and the transcribed dissertation tables.

Expected numbers are worked out by hand from small frames made here; the transcribed
tables have every row and the averages §4.2 quotes. (Each transcribed value is checked
against the dissertation's text by scripts/check_transcription.py, run by hand: the text
is not part of the project.)
"""

from __future__ import annotations

import io
from pathlib import Path

import pandas as pd
import pytest

from atepomdp.report.build import write_report
from atepomdp.report.data import dissertation_table, load_dissertation_tables
from atepomdp.report.fidelity import finding_cases
from atepomdp.report.findings.framework import summary_rows, verdict
from atepomdp.report.findings.rules import FINDINGS
from atepomdp.report.summaries import summarise_dissertation, summarise_results
from atepomdp.report.tables import results_table, to_csv, to_latex, to_markdown

PNG = b"\x89PNG\r\n\x1a\n"


def _rows(team: str, belief: str, order: str, episodes: list[dict]) -> list[dict]:
    """Per-teammate rows for one team from per-episode dicts of per-teammate tuples."""
    out = []
    for e, ep in enumerate(episodes):
        for mate, (tasks, thinking, acting) in ep["mates"].items():
            out.append(
                dict(
                    layout="sample",
                    order=order,
                    team=team,
                    belief=belief,
                    collision_cost=1,
                    episode=e,
                    teammate=mate,
                    tasks=tasks,
                    thinking=thinking,
                    acting=acting,
                    warning=0,
                    total_time=ep["total"],
                    collisions=ep["coll"],
                    resets=0,
                )
            )
    return out


@pytest.fixture
def frame() -> pd.DataFrame:
    """Two episodes of four Sample teams with numbers chosen to check by hand."""
    rows = []
    rows += _rows(
        "none",
        "",
        "random",
        [
            dict(mates={"human": (4, 4, 24)}, total=28, coll=0),
            dict(mates={"human": (4, 4, 20)}, total=24, coll=0),
        ],
    )
    rows += _rows(
        "human",
        "",
        "random",
        [
            dict(mates={"human": (2, 2, 11), "human2": (2, 2, 12)}, total=14, coll=0),
            dict(mates={"human": (2, 2, 10), "human2": (2, 2, 9)}, total=12, coll=0),
        ],
    )
    rows += _rows(
        "random",
        "",
        "random",
        [
            dict(mates={"human": (2, 2, 11), "robot": (2, 6, 11)}, total=17, coll=4),
            dict(mates={"human": (3, 3, 14), "robot": (1, 2, 5)}, total=19, coll=1),
        ],
    )
    rows += _rows(
        "ate-d",
        "partial",
        "random",
        [
            dict(mates={"human": (2, 2, 11), "robot": (2, 7, 11)}, total=20, coll=0),
            dict(mates={"human": (3, 3, 14), "robot": (1, 7, 5)}, total=21, coll=0),
        ],
    )
    return pd.DataFrame(rows)


def test_table_numbers_by_hand(frame: pd.DataFrame) -> None:
    """Means, population σ, team-only and N/A cells, worked out by hand."""
    table = results_table(frame, "sample", "random")
    assert list(table.columns) == [
        ("None", "Human"),
        ("Human", "Human"),
        ("Human", "Human2"),
        ("Random", "Human"),
        ("Random", "Robot"),
        ("ATE-POMDP (D) b_partial", "Human"),
        ("ATE-POMDP (D) b_partial", "Robot"),
    ]
    assert len(table) == 10
    # Random's human did 2 and 3 tasks: mean 2.5, population σ 0.5 (the dissertation's σ)
    assert table.loc[("Tasks Completed", "mean"), ("Random", "Human")] == 2.5
    assert table.loc[("Tasks Completed", "σ"), ("Random", "Human")] == 0.5
    assert table.loc[("Thinking Time", "mean"), ("Random", "Robot")] == 4.0
    assert table.loc[("Acting Time", "σ"), ("None", "Human")] == 2.0
    assert table.loc[("Total Time", "mean"), ("Random", "Human")] == 18.0
    assert table.loc[("Collisions", "mean"), ("Random", "Human")] == 2.5
    assert table.loc[("Collisions", "σ"), ("Random", "Human")] == 1.5
    # team metrics once per team; no collisions for None and Human (N/A)
    assert pd.isna(table.loc[("Total Time", "mean"), ("Random", "Robot")])
    assert pd.isna(table.loc[("Collisions", "mean"), ("Human", "Human")])
    assert table.loc[("Total Time", "mean"), ("Human", "Human")] == 13.0


def test_csv_markdown_latex_shapes(frame: pd.DataFrame) -> None:
    """The three formats have the table's rows and columns."""
    table = results_table(frame, "sample", "random")
    back = pd.read_csv(io.StringIO(to_csv(table)), header=[0, 1], index_col=[0, 1])
    assert back.shape == (10, 7)
    assert back.loc[("Total Time", "mean"), ("Random", "Human")] == 18.0
    md = to_markdown(table, "t").splitlines()
    rows = [line for line in md if line.startswith("| ")]
    assert len(rows) == 11 and all(r.count("|") == 7 + 3 for r in rows)
    tex = to_latex(table, "caption_x", "tab:x")
    assert tex.count(r"\\") == 12 and r"\multicolumn{2}{c}{Random}" in tex
    assert r"caption\_x" in tex


def test_dissertation_tables_have_every_row_and_the_quoted_averages() -> None:
    """12 tables with all their rows; §4.2's quoted averages agree with the transcription."""
    tables = load_dissertation_tables()
    # 12 tables; random order: 15 teammate columns x 6 rows + 8 teams x 4 rows; arranged 11 / 6
    counts = tables.groupby("table").size()
    assert len(counts) == 12
    for name, n in counts.items():
        random = tables[tables["table"] == name]["order"].iloc[0] == "random"
        assert n == (15 * 6 + 8 * 4 if random else 11 * 6 + 6 * 4), name
    # §4.2's quoted per-layout averages of the teams' total times
    quoted = {
        ("sample", "random"): 18.91,
        ("5x5b", "random"): 14.08,
        ("6x6", "arranged"): 24.08,
        ("7x7", "arranged"): 31.77,
        ("5x5c", "arranged"): 20.03,
    }
    means = tables[(tables["metric"] == "total_time") & (tables["statistic"] == "mean")]
    for (layout, order), average in quoted.items():
        part = means[(means["layout"] == layout) & (means["order"] == order)]
        assert part["value"].mean() == pytest.approx(average, abs=0.011)


def test_dissertation_table_shape_matches_ours() -> None:
    """Tables 4.1 and 4.2 come back in our tables' shape with their values."""
    t41 = dissertation_table(load_dissertation_tables(), "sample", "random")
    assert t41.shape == (10, 15)
    assert t41.loc[("Total Time", "mean"), ("Distance", "Human")] == 14.95
    assert t41.loc[("Thinking Time", "σ"), ("Random", "Robot")] == 2.99
    t42 = dissertation_table(load_dissertation_tables(), "sample", "arranged")
    assert t42.shape == (10, 11)
    assert t42.loc[("Collisions", "mean"), ("Random", "Human")] == 7.5


def test_findings_on_the_dissertations_numbers() -> None:
    """The findings' tests, applied to the dissertation's numbers, agree with hand checks."""
    summary = summarise_dissertation(load_dissertation_tables())
    by = {f.key: f for f in FINDINGS}
    # S beats D in every random-order table (worked out by hand from tables 4.1, 4.3–4.5,
    # 4.9, 4.10: e.g. Sample 18.0 < 19.8 and 18.15 < 20.9)
    assert verdict(by["s-over-d"].test(summary)) == "holds"
    # Sample random: S partial 18.0 + 0c meets Distance (14.95 - 0.35) + 0.35c at c = 3.4/0.35
    case = by["sample-s-distance"].test(summary)[0]
    assert case.holds and f"{3.4 / 0.35:.2f}" in case.detail
    # arranged order: D partial loses to Distance on Sample (19 vs 18.2) and 5x5A (17 vs 16.45)
    assert verdict(by["d-arranged"].test(summary)) == "partly (4 of 6)"


def test_summary_rows_keep_each_teams_first_row_as_plain_values() -> None:
    """A team is looked up by (layout, order, team, belief); a repeated one keeps its
    first row, and the values are plain Python numbers, as a row's `to_dict` gives."""
    summary = pd.DataFrame(
        {
            "layout": ["sample", "sample", "sample"],
            "order": ["random", "random", "random"],
            "team": ["human", "ate-d", "human"],
            "belief": ["", "partial", ""],
            "total": [12.5, 19.75, 99.0],
            "collisions": [0.0, float("nan"), 1.0],
        }
    )
    rows = summary_rows(summary)
    assert set(rows) == {
        ("sample", "random", "human", ""),
        ("sample", "random", "ate-d", "partial"),
    }
    human = rows[("sample", "random", "human", "")]
    assert human == summary.iloc[0].to_dict()
    assert type(human["total"]) is float and human["total"] == 12.5
    assert pd.isna(rows[("sample", "random", "ate-d", "partial")]["collisions"])


def test_finding_cases_test_each_finding_on_both_sides(frame: pd.DataFrame) -> None:
    """Tested once, each finding has the cases its own test gives on our summary and on
    the dissertation's numbers of the tables ours ran (here Sample in random order only)."""
    tables = load_dissertation_tables()
    ours = summarise_results(frame)
    sample = summarise_dissertation(tables)
    sample = sample[(sample["layout"] == "sample") & (sample["order"] == "random")]
    found = finding_cases(frame, tables)
    assert [finding.key for finding, _, _ in found] == [f.key for f in FINDINGS]
    for finding, mine, theirs in found:
        assert mine == finding.test(ours)
        assert theirs == finding.test(sample)
    # table 4.1: Human 13.6 is below every robot team (the best, Distance, 14.95)
    human_bound = next(theirs for finding, _, theirs in found if finding.key == "human-bound")
    assert [(c.where, c.holds) for c in human_bound] == [("sample/random", True)]


def test_write_report_files(frame: pd.DataFrame, tmp_path: Path) -> None:
    """write_report writes every file, with the numbers of the frames given."""
    arranged = frame[frame["team"] != "ate-d"].assign(order="arranged")
    results = pd.concat([frame, arranged], ignore_index=True)
    sweep = results[results["team"] == "random"].assign(collision_cost=0)
    sweep["total_time"] -= sweep["collisions"]
    solver = pd.DataFrame(
        [
            dict(
                model="m1",
                layout="sample",
                variant="D",
                perspective="H",
                tasks="ABCD",
                states=25,
                method="incprune",
                vectors=3,
                seconds=0.1,
                check=0.0,
            )
        ]
    )
    source = tmp_path / "m1.alpha"
    source.write_text("0\n1 2\n\n")
    report = write_report(
        tmp_path / "out",
        results,
        sweep,
        episodes=2,
        seed=0,
        costs=[0, 1, 2],
        solver=solver,
        model_files=[source],
    )
    out = tmp_path / "out"
    text = report.read_text()
    for heading in (
        "## Solved models",
        "## Sample gridworld against the dissertation",
        "## Fidelity: this reproduction against the dissertation's tables",
        "## Findings of §4.3",
        "## Tables",
        "## Figures",
    ):
        assert heading in text
    for stem in ("sample-random", "sample-arranged"):
        for suffix in (".csv", ".md", ".tex"):
            assert (out / "tables" / f"{stem}{suffix}").is_file()
    pngs = sorted((out / "figures").glob("*.png"))
    assert [p.name for p in pngs] == [
        "fidelity-z.png",
        "fig4.11-sample-collision-cost.png",
        "fig4.4-sample-total-time.png",
    ]
    cells = pd.read_csv(out / "fidelity.csv", keep_default_na=False)
    assert set(cells["table"].astype(str)) == {"4.1", "4.2"}
    assert all(p.read_bytes()[:8] == PNG for p in pngs)
    assert (out / "models" / "m1.alpha").read_text() == "0\n1 2\n\n"
    sweep_csv = pd.read_csv(out / "sweep.csv", keep_default_na=False)
    random0 = sweep_csv[(sweep_csv["team"] == "random") & (sweep_csv["collision_cost"] == 0)]
    # random/random episodes: totals 17, 19 with 4, 1 collisions -> c = 0: (13 + 18) / 2
    assert random0[random0["order"] == "random"]["total_time"].iloc[0] == 15.5
    assert random0[random0["order"] == "random"]["eq41_total_time"].iloc[0] == 15.5
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]
