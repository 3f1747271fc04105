"""`atepomdp trace`: the belief after each observation, and its PNG (figures 4.1/4.2)."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from atepomdp import layouts
from atepomdp.behaviours import learn_behaviours
from atepomdp.cli import cli


def _supports(output: str) -> list[set[str]]:
    """The states named after each observation line (`t=..: wait, saw z -> s:p ...`)."""
    found = []
    for line in output.splitlines():
        if line.startswith("t=") and "-> " in line:
            found.append(
                {pair.split(":")[0] for pair in line.split("-> ")[1].split() if ":" in pair}
            )
    return found


def test_partial_trace_without_policy_narrows_to_the_matching_prefixes(tmp_path):
    png = tmp_path / "trace.png"
    result = CliRunner().invoke(
        cli, ["trace", "sample", "-p", "H", "-t", "D", "--no-policy", "--png", str(png)]
    )
    assert result.exit_code == 0, result.output
    behaviours = learn_behaviours(layouts.load("sample"))
    mine = behaviours.of("H", "D").labels
    trajectories = behaviours.from_perspective("H")
    supports = _supports(result.output)
    for k in range(1, len(mine) + 1):  # after k observations: the trajectories sharing them
        expected = {
            f"t{i}_{t.task}_{k}"
            for i, t in enumerate(trajectories, start=1)
            if t.labels[:k] == mine[:k]
        }
        assert supports[k - 1] == expected
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_full_trace_starts_over_every_non_terminal_state():
    result = CliRunner().invoke(
        cli, ["trace", "sample", "-p", "A", "-t", "C", "--belief", "full", "--no-policy"]
    )
    assert result.exit_code == 0, result.output
    behaviours = learn_behaviours(layouts.load("sample"))
    n = sum(len(t) + 1 for t in behaviours.from_perspective("A"))
    first = result.output.splitlines()[1]
    assert first.startswith("b0: ") and f"{1 / n:.3f}" in first


def test_solved_policy_indicates_the_true_task(solver_binary, tmp_path, monkeypatch):
    monkeypatch.setenv("ATEPOMDP_CACHE", str(tmp_path / "cache"))
    result = CliRunner().invoke(
        cli, ["trace", "sample", "-p", "A", "-t", "C", "--pomdp-solve", str(solver_binary)]
    )
    assert result.exit_code == 0, result.output
    assert "human_C is right" in result.output
    supports = _supports(result.output)
    assert supports[-1] == {"terminal"}  # the indicating action ends the episode
    (certain,) = supports[-2]  # D indicates only once a single state is left
    assert certain.startswith("t2_C_")


@pytest.mark.parametrize(
    ("args", "hint"), [(["-t", "Q"], "--task"), (["-t", "A", "--k", "99"], "--k")]
)
def test_bad_task_or_k_is_a_usage_error(args, hint):
    result = CliRunner().invoke(cli, ["trace", "sample", "--no-policy", *args])
    assert result.exit_code == 2 and hint in result.output
