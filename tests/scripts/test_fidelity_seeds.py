"""scripts/fidelity_seeds.py: its seed lists, and which drawn placements it re-runs (those
that brought the most robot cells within 2 SE in a bound_teams run, every team run)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from helpers import load_script

seeds = load_script("fidelity_seeds")


def test_seed_ranges_include_both_ends_and_lists_keep_their_order() -> None:
    assert seeds.parse_seeds("0-3") == [0, 1, 2, 3]
    assert seeds.parse_seeds("5") == [5]
    assert seeds.parse_seeds("4,1,7") == [4, 1, 7]


def _write_run(out: Path, rows: list[tuple[str, bool, list[float]]]) -> None:
    """A bound_teams folder for 6x6: per placement, whether drawn, and its cells' z."""
    folder = out / "6x6"
    folder.mkdir(parents=True)
    frame = pd.DataFrame(
        [
            dict(table="4.9", layout="6x6", team="distance", placement=grid, drawn=drawn, z=z)
            for grid, drawn, zs in rows
            for z in zs
        ]
    )
    frame.to_csv(folder / "placements.csv", index=False)
    pd.DataFrame([dict(layout="6x6", found=len(rows), drawn=10)]).to_csv(
        folder / "draws.csv", index=False
    )


def test_the_drawn_placements_with_most_cells_within_come_first(tmp_path: Path) -> None:
    _write_run(
        tmp_path,
        [
            ("P-shipped", False, [0.0, 0.0, 0.0]),  # not drawn: never re-run as a draw
            ("P-one", True, [0.5, 2.5, -3.0]),  # 1 within
            ("P-three", True, [0.1, -1.9, 2.0]),  # 3 within (|z| = 2 counts)
            ("P-two", True, [2.1, 1.0, -0.4]),  # 2 within
            ("P-short", True, [0.0, 0.0]),  # fewer cells: not every team ran on it
        ],
    )
    assert seeds.best_drawn(tmp_path, "6x6", 2) == [("P-three", 3), ("P-two", 2)]
    assert [p for p, _ in seeds.best_drawn(tmp_path, "6x6", 9)] == ["P-three", "P-two", "P-one"]
