"""A reduced reproduction end to end: Sample only, 2 episodes, costs 0 and 1.

Runs the real command (simulation, solver, cache in a temporary folder) and checks the
files and their structure, that the tables (with the full-model teams' columns) agree
with the per-episode CSV, invariants of the simulation standard, the Appendix B
table's structure, byte-identical tables from the same seed, and resuming.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import pandas as pd
import pytest
from helpers import run_cli

pytestmark = pytest.mark.slow  # a whole reduced reproduction, twice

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
    "ATE-POMDP full (D) b_partial",
    "ATE-POMDP full (S) b_partial",
    "ATE-POMDP full (D) b_full",
    "ATE-POMDP full (S) b_full",
]
FULL_GROUPS = 4 + 2  # the full-model teams' groups: D and S in random order, D in arranged


def _reproduce(out: Path, *extra: str) -> str:
    """Run `atepomdp reproduce` on the reduced plan; its output."""
    code, printed, err = run_cli(["reproduce", "--out", str(out), *ARGS, *extra])
    assert code == 0, printed + err
    return printed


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
    assert table.shape == (10, 23)  # 5 metrics x (mean, σ); None 1 + 11 teams x 2 teammates
    arranged = pd.read_csv(out / "tables" / "sample-arranged.csv", header=[0, 1], index_col=[0, 1])
    assert arranged.shape == (10, 15) and not any("(S)" in t for t, _ in arranged.columns)
    assert [t for t in dict.fromkeys(t for t, _ in arranged.columns) if "full (D)" in t] == [
        "ATE-POMDP full (D) b_partial",
        "ATE-POMDP full (D) b_full",
    ]
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert figures == [
        "fidelity-z.png",
        "fig4.11-sample-collision-cost.png",
        "fig4.4-sample-total-time.png",
    ]
    for png in [*(out / "figures").glob("*.png"), *(out / "layouts").glob("*.png")]:
        assert png.read_bytes()[:8] == PNG
    assert (out / "layouts" / "sample.png").is_file()
    solver = pd.read_csv(out / "solver.csv")
    # sample: D models from H and the four objects; S models over every task subset
    # (H: 2^4 - 1 = 15, each object: 2^3 - 1 = 7)  ->  5 + 15 + 4 * 7; full models: one D,
    # and one S per set of remaining tasks (2^4 - 1)
    assert len(solver) == 5 + 15 + 4 * 7 + 1 + 15
    assert set(solver["method"]) <= {"incprune", "grid"}
    full = solver[solver["perspective"] == "full"]
    # every perspective's trajectories in one model: H's 4 + each object's 3, each with
    # its k = 0..len states, plus terminal (113 states for Sample)
    assert full.loc[full["variant"] == "D", "states"].tolist() == [113]
    assert sorted(full.loc[full["variant"] == "S", "tasks"]) == sorted(
        "".join(c) for r in range(1, 5) for c in itertools.combinations("ABCD", r)
    )
    assert full["reason"].astype(str).str.len().gt(0).all()  # the rule's line, every model
    # the rule's columns: a decision per model, its forecast and what the attempt did
    assert set(solver["decision"]) <= {"exact", "grid"}
    assert (solver["method"] == "incprune").eq(solver["decision"] == "exact").all()
    assert not solver["miss"].any()
    for name in solver["model"]:
        assert (out / "models" / "sample" / f"{name}.POMDP").read_text().startswith("#")
        assert (out / "models" / "sample" / f"{name}.alpha").stat().st_size > 0
    checked = solver["check"].dropna()
    assert len(checked) > 0 and (checked.abs() < 1e-6).all()  # grid = exact at start beliefs
    # the location study: every layout of the run and Two-Starts, with the option off and on;
    # the same states, more observations (a (move, cell) pair per observation)
    location = pd.read_csv(out / "location.csv")
    assert set(location["layout"]) == {"sample", "two-starts"}
    for _, part in location.groupby(["layout", "team", "belief"]):
        assert sorted(part["location_observations"]) == [False, True]
        off, on = (part[part["location_observations"] == v].iloc[0] for v in (False, True))
        assert on["states"] == off["states"] and on["observations"] > off["observations"]
    report = (out / "report.md").read_text()
    assert report.count("| two-starts | ate-d | ") == 4  # D: 2 beliefs x off/on
    # the rule's decisions in a sentence, counted from the table independently
    grid = solver["decision"] == "grid"
    untried = grid & solver["predicted"].isna()
    assert (
        f"Of the {len(solver)} models, {(~grid).sum()} were solved exactly and {grid.sum()} "
        f"by the grid: {(grid & ~untried).sum()} stopped by the forecast"
    ) in report
    assert f"{untried.sum()} not tried" in report and "and 0 misses" in report
    for heading in (
        "## Solved models",
        "## Sample gridworld against the dissertation",
        "## Findings of §4.3",
        "## Figures",
        "## Gridworlds",
        "## Full single model against the per-perspective models",
        "## Appendix B",
        "## Location observations",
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
    assert episodes.groupby(["order", "team", "belief"]).ngroups == 8 + 6 + FULL_GROUPS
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
    # the full-model teams' columns are the same means of their own episodes
    for team, label in (("ate-d-full", "ATE-POMDP full (D)"), ("ate-s-full", "ATE-POMDP full (S)")):
        for belief in ("partial", "full"):
            runs = part[(part["team"] == team) & (part["belief"] == belief)]
            robot = runs[runs["teammate"] == "robot"]
            once = runs.drop_duplicates("episode")
            assert len(once) == 2
            column = f"{label} b_{belief}"
            assert table.loc[("Total Time", "mean"), (column, "Human")] == pytest.approx(
                once["total_time"].mean(), abs=1e-4
            )
            assert table.loc[("Collisions", "mean"), (column, "Human")] == pytest.approx(
                once["collisions"].mean(), abs=1e-4
            )
            assert table.loc[("Thinking Time", "mean"), (column, "Robot")] == pytest.approx(
                robot["thinking"].mean(), abs=1e-4
            )
    # the report's comparison rows are the same means
    report = (out / "report.md").read_text()
    section = report.split("## Full single model", 1)[1].split("\n## ", 1)[0]
    d_full = part[(part["team"] == "ate-d-full") & (part["belief"] == "partial")]
    d_full = d_full.drop_duplicates("episode")
    means = [d_full[m].mean() for m in ("total_time", "collisions", "resets")]
    row = "| sample | random | partial | ATE-POMDP full (D) | " + " | ".join(
        f"{m:.2f}" for m in means
    )
    assert row in section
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


def test_appendix_b_table(run: tuple[Path, str]) -> None:
    """report.md's Appendix B: 8 (start, task) rows with the learned trajectories; the
    start-agnostic model loses one intention of each pair of starts with equal moves
    (the dissertation's 6/8), one model per start gets all 8."""
    from atepomdp import layouts
    from atepomdp.behaviours import learn_behaviours

    out, _ = run
    section = (out / "report.md").read_text().split("## Appendix B", 1)[1].split("\n## ", 1)[0]
    rows = [line.split(" | ") for line in section.splitlines() if re.match(r"\| H\d \|", line)]
    assert len(rows) == 8
    layout = layouts.load("two-starts")
    behaviours = learn_behaviours(layout)
    intentions = {(r[0].lstrip("| "), r[1]) for r in rows}
    assert intentions == {(s, t) for s in ("H1", "H2") for t in layout.tasks}
    for row in rows:
        moves = behaviours.of(row[0].lstrip("| "), row[1]).labels
        assert row[2] == " ".join(moves)
        for cell in row[3:]:
            waits = int(re.search(r"\((\d+)\)", cell).group(1))
            assert 0 <= waits <= len(moves)
    # pairs of intentions from different starts with the same moves, from the behaviours
    walks = {(s, t): tuple(behaviours.of(s, t).labels) for s, t in intentions}
    twins = [
        (a, b) for a in walks for b in walks if a < b and a[0] != b[0] and walks[a] == walks[b]
    ]
    assert len(twins) == 2
    totals = next(line for line in section.splitlines() if line.startswith("| **correct**"))
    counts = [int(n) for n in re.findall(r"\*\*(\d)/8\*\*", totals)]
    assert counts == [8 - len(twins), 8, 8]  # agnostic 6/8, per start 8/8, location obs. 8/8
    assert "6/8" in section and "8/8" in section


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
        victim = next((second / "runs").glob("episodes2-*/sample/*/ate-d-full/c1.csv"))
        victim.unlink()
        output = _reproduce(second)
        assert "experiments: 1 configurations simulated, 19 resumed" in output
        assert "cost sweep: 0 configurations simulated, 16 resumed" in output
        assert "0 reused" not in output and "partly warm run" in output
        assert "warm run" in _reproduce(second).splitlines()[-1]
        for path in (out / "tables").iterdir():
            assert (second / "tables" / path.name).read_bytes() == path.read_bytes()
        other = _reproduce(tmp_path / "c", "--seed", "1")
        assert "wall time" in other
        assert (tmp_path / "c" / "episodes.csv").read_bytes() != (out / "episodes.csv").read_bytes()
    finally:
        mp.undo()
