"""How far the fidelity headline moves with the seed and the placements tried.

The counts are written by a long run of scripts/fidelity_seeds.py. These tests check the
report's arithmetic on counts made up by hand, and that the shipped file is what today's
code gives: its shipped placements are the layouts that ship, and Sample's count in seed
0, simulated again, is the file's.
"""

from __future__ import annotations

import pandas as pd
import pytest
from helpers import load_script

from atepomdp import layouts
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.departures import headline_over_placements, load_fidelity_seeds


def _counts(
    rows: list[tuple[str, str, bool, list[int]]], breaking: tuple[str, ...] = ()
) -> pd.DataFrame:
    """Rows of the shipped file's shape from (layout, placement, shipped, per-seed counts);
    the placements in ``breaking`` break what the text says of their layout."""
    return pd.DataFrame(
        [
            {
                "layout": layout,
                "placement": placement,
                "shipped": shipped,
                "keeps_prose": placement not in breaking,
                "seed": seed,
                "within": n,
            }
            for layout, placement, shipped, counts in rows
            for seed, n in enumerate(counts)
        ]
    )


def _cells(per_layout: dict[str, int]) -> pd.DataFrame:
    """Fidelity cells: only their layouts matter here."""
    return pd.DataFrame({"layout": [name for name, n in per_layout.items() for _ in range(n)]})


def test_the_headline_over_seeds_and_the_best_placement_of_each_layout() -> None:
    # 20 cells, so 80% is 16. Shipped totals per seed: 10 + 4 = 14, 12 + 2 = 14 and
    # 8 + 3 = 11, median 14 (11 to 14). Best per layout by median over the seeds:
    # a: shipped 10, drawn 11 → 11; b: shipped 3, drawn 5 → 5; together 16.
    counts = _counts(
        [
            ("a", "A.H", True, [10, 12, 8]),
            ("a", "H.A", False, [11, 9, 13]),
            ("b", "B.H", True, [4, 2, 3]),
            ("b", "HB.", False, [5, 5, 1]),
        ]
    )
    text = headline_over_placements(_cells({"a": 12, "b": 8}), counts)[0]
    assert "a median of 14 of 20 cells within 2 SE (11 to 14; 80% is 16)" in text
    assert "its shipped placement and 1 drawn ones" in text
    assert "gives 16; so the best choice among the placements tried reaches 16 under" in text


def test_the_bar_not_reached_is_said_only_when_no_choice_reaches_it() -> None:
    counts = _counts([("a", "A.H", True, [10, 11, 12]), ("a", "H.A", False, [12, 12, 9])])
    text = headline_over_placements(_cells({"a": 16}), counts)[0]  # 80% of 16 is 12.8: 13
    assert "median of 11 of 16" in text
    assert "gives 12; so the best choice among the placements tried does not reach 13" in text
    # a placement whose median is at the bar reaches it
    reaching = _counts([("a", "A.H", True, [10, 11, 13]), ("a", "H.A", False, [13, 13, 9])])
    assert "tried reaches 13" in headline_over_placements(_cells({"a": 16}), reaching)[0]


def test_placements_that_break_the_text_are_counted_apart() -> None:
    # b's drawn placement does best (14) but breaks the text; keeping it, b gives 3
    counts = _counts(
        [
            ("a", "A.H", True, [10, 10, 10]),
            ("b", "B.H", True, [3, 2, 4]),
            ("b", "HB.", False, [5, 4, 6]),
        ],
        breaking=("HB.",),
    )
    text = headline_over_placements(_cells({"a": 12, "b": 4}), counts)[0]  # bar 13
    assert "gives 15, and 13 among those that keep what the text says" in text
    assert "breaks it on 1 layout: b 5 against 3); so the best choice that keeps the text" in text
    assert "keeps the text reaches 13 under these rules" in text


def test_the_headline_is_not_read_against_other_layouts() -> None:
    counts = _counts([("a", "A.H", True, [10, 11, 12])])
    assert headline_over_placements(_cells({"a": 16, "mine": 3}), counts) == []
    assert headline_over_placements(_cells({"a": 16}), counts.iloc[0:0]) == []


def test_the_shipped_counts_are_of_the_layouts_that_ship() -> None:
    placement = load_script("fit_layouts").Placement
    counts = load_fidelity_seeds()
    shipped = counts[counts["shipped"]].drop_duplicates("layout").set_index("layout")
    assert set(shipped.index) == set(layouts.CHAPTER_4)
    for name in layouts.CHAPTER_4:
        assert shipped.loc[name, "placement"] == placement.of(layouts.load(name)).text(), name
    assert shipped["keeps_prose"].all()  # what the text says of each layout, it keeps
    per = counts.groupby(["layout", "placement"])["seed"].apply(sorted)
    assert len({tuple(seeds) for seeds in per}) == 1  # every placement in the same seeds


@pytest.mark.slow
def test_samples_count_in_seed_0_is_what_todays_code_gives() -> None:
    seeds = load_script("fidelity_seeds")
    placement = load_script("fit_layouts").Placement.of(layouts.load("sample"))
    counts = load_fidelity_seeds()
    theirs = counts[(counts["layout"] == "sample") & (counts["seed"] == 0)]["within"]
    mine = seeds.within_by_seed(placement, "sample", [0], load_dissertation_tables())
    assert mine == [int(theirs.iloc[0])]
