"""A reduced reproduction end to end: Sample only, 2 episodes, costs 0 and 1.

Runs the real command (simulation, solver, cache in a temporary folder) and checks the
files and their structure, that the tables agree with the per-episode CSV, invariants
of the simulation standard, byte-identical tables from the same seed, and resuming.
"""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner

from atepomdp.cli import cli

ARGS = [
    "--episodes",
    "2",
    "--layouts",
    "sample",
    "--collision-costs",
    "0,1",
    "--jobs",
    "2",
    "--solve-budget",
    "2",
]
PNG = b"\x89PNG\r\n\x1a\n"
GROUPS_RANDOM = [
    "None",
    "Human",
    "Random",
    "Distance",
    "ATE-POMDP (D) b_partial",
    "ATE-POMDP (S) b_partial",
    "ATE-POMDP (D) b_full",
    "ATE-POMDP (S) b_full",
]


def _reproduce(out: Path, *extra: str) -> str:
    """Run `atepomdp reproduce` on the reduced plan; its output."""
    result = CliRunner().invoke(cli, ["reproduce", "--out", str(out), *ARGS, *extra])
    assert result.exit_code == 0, result.output + repr(result.exception)
    return result.output


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory, solver_binary: Path) -> tuple[Path, str]:
    """One reduced reproduction with its own solver cache, shared by the tests."""
    root = tmp_path_factory.mktemp("e2e")
    mp = pytest.MonkeyPatch()
    mp.setenv("ATEPOMDP_CACHE", str(root / "cache"))
    try:
        yield root / "a", _reproduce(root / "a")
    finally:
        mp.undo()


def test_files_and_structure(run: tuple[Path, str]) -> None:
    """Every output exists, with the tables', solver's and report's structure."""
    out, output = run
    assert "wrote" in output and "wall time" in output
    for order in ("random", "arranged"):
        for suffix in (".csv", ".md", ".tex"):
            assert (out / "tables" / f"sample-{order}{suffix}").stat().st_size > 0
    table = pd.read_csv(out / "tables" / "sample-random.csv", header=[0, 1], index_col=[0, 1])
    assert list(dict.fromkeys(t for t, _ in table.columns)) == GROUPS_RANDOM
    assert table.shape == (10, 15)  # 5 metrics x (mean, σ); None 1 + 7 teams x 2 teammates
    arranged = pd.read_csv(out / "tables" / "sample-arranged.csv", header=[0, 1], index_col=[0, 1])
    assert arranged.shape == (10, 11) and not any("(S)" in t for t, _ in arranged.columns)
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert figures == ["fig4.11-sample-collision-cost.png", "fig4.4-sample-total-time.png"]
    for png in [*(out / "figures").glob("*.png"), *(out / "layouts").glob("*.png")]:
        assert png.read_bytes()[:8] == PNG
    assert (out / "layouts" / "sample.png").is_file()
    solver = pd.read_csv(out / "solver.csv")
    # sample: D models from H and the four objects; S models over every task subset
    # (H: 2^4 - 1 = 15, each object: 2^3 - 1 = 7)  ->  5 + 15 + 4 * 7
    assert len(solver) == 5 + 15 + 4 * 7
    assert set(solver["method"]) <= {"incprune", "grid"}
    for name in solver["model"]:
        assert (out / "models" / "sample" / f"{name}.POMDP").read_text().startswith("#")
        assert (out / "models" / "sample" / f"{name}.alpha").stat().st_size > 0
    checked = solver["check"].dropna()
    assert len(checked) > 0 and (checked.abs() < 1e-6).all()  # grid = exact at start beliefs
    report = (out / "report.md").read_text()
    for heading in (
        "## Solved models",
        "## Sample gridworld against the dissertation",
        "## Findings of §4.3",
        "## Figures",
        "## Gridworlds",
    ):
        assert heading in report
    assert (
        len(re.findall(r"^\| .* \| \*\*(holds|partly|does not hold|not tested)", report, re.M))
        == 12
    )


def test_tables_agree_with_the_episodes(run: tuple[Path, str]) -> None:
    """Tables and sweep agree with episodes.csv; invariants of the standard hold."""
    out, _ = run
    episodes = pd.read_csv(out / "episodes.csv", keep_default_na=False)
    assert (episodes["collision_cost"] == 1).all()
    assert episodes.groupby(["order", "team", "belief"]).ngroups == 8 + 6
    # every episode completes the four objects of Sample exactly once between the teammates
    tasks = episodes.groupby(["order", "team", "belief", "episode"])["tasks"].sum()
    assert (tasks == 4).all()
    alone = episodes[episodes["team"] == "none"]
    assert (alone["total_time"] == alone["thinking"] + alone["acting"]).all()
    assert (episodes[episodes["team"].isin(["none", "human"])]["collisions"] == 0).all()
    table = pd.read_csv(out / "tables" / "sample-random.csv", header=[0, 1], index_col=[0, 1])
    part = episodes[episodes["order"] == "random"]
    rnd = part[(part["team"] == "random") & (part["teammate"] == "robot")]
    assert table.loc[("Tasks Completed", "mean"), ("Random", "Robot")] == pytest.approx(
        rnd["tasks"].mean(), abs=1e-4
    )
    assert table.loc[("Thinking Time", "σ"), ("Random", "Robot")] == pytest.approx(
        rnd["thinking"].std(ddof=0), abs=1e-4
    )
    d = part[(part["team"] == "ate-d") & (part["belief"] == "full") & (part["teammate"] == "human")]
    assert table.loc[("Total Time", "mean"), ("ATE-POMDP (D) b_full", "Human")] == pytest.approx(
        d["total_time"].mean(), abs=1e-4
    )
    sweep = pd.read_csv(out / "sweep.csv", keep_default_na=False)
    at1 = sweep[
        (sweep["collision_cost"] == 1) & (sweep["order"] == "random") & (sweep["team"] == "random")
    ]
    assert at1["total_time"].iloc[0] == pytest.approx(rnd["total_time"].mean())
    # eq. 4.1 at c = 1 is the experiment itself
    assert (
        sweep[sweep["collision_cost"] == 1]["total_time"]
        - sweep[sweep["collision_cost"] == 1]["eq41_total_time"]
    ).abs().max() < 1e-9


def test_same_seed_same_tables_and_resume(run: tuple[Path, str], tmp_path: Path) -> None:
    """Same seed → same bytes; a missing result is all that is redone."""
    out, _ = run
    mp = pytest.MonkeyPatch()
    mp.setenv("ATEPOMDP_CACHE", str(out.parent / "cache"))
    try:
        second = tmp_path / "b"
        _reproduce(second, "--jobs", "1")
        for path in (out / "tables").iterdir():
            assert (second / "tables" / path.name).read_bytes() == path.read_bytes(), path.name
        assert (second / "episodes.csv").read_bytes() == (out / "episodes.csv").read_bytes()
        # an interrupted run: one configuration's result is missing; only it is simulated
        victim = next((second / "runs").rglob("ate-d-full/c1.csv"))
        victim.unlink()
        output = _reproduce(second)
        assert "experiments: 1 configurations simulated, 13 resumed" in output
        assert "cost sweep: 0 configurations simulated, 10 resumed" in output
        assert "0 reused" not in output and "partly warm run" in output
        assert "warm run" in _reproduce(second).splitlines()[-1]
        for path in (out / "tables").iterdir():
            assert (second / "tables" / path.name).read_bytes() == path.read_bytes()
        other = _reproduce(tmp_path / "c", "--seed", "1")
        assert "wall time" in other
        assert (tmp_path / "c" / "episodes.csv").read_bytes() != (out / "episodes.csv").read_bytes()
    finally:
        mp.undo()
