"""The solver table carries the planner's rule: forecast, decision, exact attempt, miss.

Solves Sample's D models (one grows too fast for its budget, four level off) through
`prepare_policies` with its own cache, and checks each row against the rule's meaning:
an exact row's forecast is within its budget and its method incprune; a stopped row's
forecast is over the budget after fewer epochs than the horizon; a model never tried has
no forecast. A second preparation in the same folder, with the model files gone but the
remembered decisions kept, does not attempt the stopped model again, and gives the same
rule columns.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest

from atepomdp.ate.planning import OUTCOME_COLUMNS
from atepomdp.experiment.grid import experiment_grid
from atepomdp.experiment.solving import SOLVER_COLUMNS, build, needed_models, prepare_policies

#: the four level-off models' largest forecasts are about 55 s, the start model's far more
BUDGET = 100.0


@pytest.fixture
def prepared(
    tmp_path: Path, solver_binary: Path, monkeypatch: pytest.MonkeyPatch
) -> tuple[pd.DataFrame, Path]:
    """Sample's ate-d and ate-d-full models prepared into a fresh folder and cache."""
    monkeypatch.setenv("ATEPOMDP_CACHE", str(tmp_path / "cache"))
    configs = experiment_grid(("sample",), teams=["ate-d", "ate-d-full"])
    solved = prepare_policies(configs, tmp_path / "models", budget=BUDGET)
    return solved.table, tmp_path / "models"


def test_the_table_has_the_rule_columns(prepared: tuple[pd.DataFrame, Path]) -> None:
    table, _ = prepared
    assert list(table.columns) == list(SOLVER_COLUMNS)
    assert set(OUTCOME_COLUMNS) <= set(table.columns)
    assert len(table) == 5 + 1  # D from H and the four objects, and the full D model


def test_each_row_follows_the_rule(prepared: tuple[pd.DataFrame, Path]) -> None:
    table, _ = prepared
    rows = {row["model"]: row for row in table.to_dict("records")}
    assert {row["decision"] for row in rows.values()} == {"exact", "grid"}
    for name, row in rows.items():
        horizon = build(next(e for e in needed_models("sample", ["D", "D-full"]) if e.name == name))
        assert not row["miss"]
        if row["decision"] == "exact":
            assert row["method"] == "incprune"
            assert 0 < row["predicted"] <= BUDGET
            assert row["exact_seconds"] >= 0
        elif math.isnan(row["predicted"]):  # not tried: too large a full model
            assert row["method"] == "grid" and row["exact_epochs"] == 0
            assert "not tried" in row["reason"]
        else:  # stopped by the forecast
            assert row["method"] == "grid"
            assert row["predicted"] > BUDGET
            assert 0 < row["exact_epochs"] < horizon.horizon
            assert f"after epoch {row['exact_epochs']}" in row["reason"]


def test_remembered_decisions_are_not_retried(
    prepared: tuple[pd.DataFrame, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    table, folder = prepared
    memory = json.loads((folder / "methods.json").read_text())
    assert len(memory) == len(table)
    for path in folder.rglob("*.alpha"):
        path.unlink()  # the files are gone: every model is planned again
    tried: list[str] = []
    from atepomdp.ate import planning

    attempt = planning.Planner.attempt

    def counting(self: planning.Planner, model: object) -> object:
        tried.append(model.name)  # type: ignore[attr-defined]
        return attempt(self, model)  # type: ignore[arg-type]

    monkeypatch.setattr(planning.Planner, "attempt", counting)
    configs = experiment_grid(("sample",), teams=["ate-d", "ate-d-full"])
    again = prepare_policies(configs, folder, budget=BUDGET).table
    sent_to_grid = set(table.loc[table["decision"] == "grid", "model"])
    assert not sent_to_grid & set(tried)  # the grid decisions were remembered
    assert set(tried) == set(table.loc[table["decision"] == "exact", "model"])
    same = ["model", "method", "decision", "predicted", "exact_epochs", "miss", "reason"]
    pd.testing.assert_frame_equal(again[same], table[same])
