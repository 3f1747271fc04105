"""`atepomdp trace`: the belief after each observation, and its PNG (figures 4.1/4.2)."""

from __future__ import annotations

import pytest
from helpers import run_cli, shipped_behaviours

from atepomdp import layouts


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
    code, out, err = run_cli(
        ["trace", "sample", "-p", "H", "-t", "D", "--no-policy", "--png", str(png)]
    )
    assert code == 0, err
    behaviours = shipped_behaviours("sample")
    mine = behaviours.of("H", "D").labels
    trajectories = behaviours.from_perspective("H")
    supports = _supports(out)
    for k in range(1, len(mine) + 1):  # after k observations: the trajectories sharing them
        expected = {
            f"t{i}_{t.task}_{k}"
            for i, t in enumerate(trajectories, start=1)
            if t.labels[:k] == mine[:k]
        }
        assert supports[k - 1] == expected
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_full_trace_starts_over_every_non_terminal_state():
    code, out, err = run_cli(
        ["trace", "sample", "-p", "A", "-t", "C", "--belief", "full", "--no-policy"]
    )
    assert code == 0, err
    behaviours = shipped_behaviours("sample")
    n = sum(len(t) + 1 for t in behaviours.from_perspective("A"))
    first = out.splitlines()[1]
    assert first.startswith("b0: ") and f"{1 / n:.3f}" in first


def test_solved_policy_indicates_the_true_task(solver_binary):
    code, out, err = run_cli(
        ["trace", "sample", "-p", "A", "-t", "C", "--pomdp-solve", str(solver_binary)]
    )
    assert code == 0, err
    assert "human_C is right" in out
    supports = _supports(out)
    assert supports[-1] == {"terminal"}  # the indicating action ends the episode
    (certain,) = supports[-2]  # D indicates only once a single state is left
    assert certain.startswith("t2_C_")


@pytest.mark.parametrize(
    ("args", "hint"), [(["-t", "Q"], "--task"), (["-t", "A", "--k", "99"], "--k")]
)
def test_bad_task_or_k_is_a_usage_error(args, hint):
    code, _, err = run_cli(["trace", "sample", "--no-policy", *args])
    assert code == 2 and hint in err


def test_full_model_from_anywhere_keeps_every_start_whose_moves_agree(tmp_path):
    """Two-Starts, the full model, the belief over both starts: after the person's whole
    trajectory H1->A the trajectories left are those from a start with the same moves
    (Appendix B's twins, H1->A and H2->C), found here from the behaviours themselves."""
    png = tmp_path / "full.png"
    args = ["trace", "two-starts", "-p", "H1", "-t", "A", "--full", "--anywhere"]
    code, out, err = run_cli([*args, "--no-policy", "--png", str(png)])
    assert code == 0, err
    layout = layouts.load("two-starts")
    behaviours = shipped_behaviours("two-starts")
    mine = behaviours.of("H1", "A").labels
    twins = {
        f"t{t.perspective}_{t.task}_{len(mine)}"
        for start in layout.start_names
        for t in behaviours.from_perspective(start)
        if t.labels == mine
    }
    assert len(twins) == 2
    assert _supports(out)[len(mine) - 1] == twins
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_full_model_from_one_perspective_with_the_policy(solver_binary):
    """Sample's full D model from A: one down leaves only A->C, and D names C."""
    args = ["trace", "sample", "-p", "A", "-t", "C", "--full"]
    code, out, err = run_cli([*args, "--pomdp-solve", str(solver_binary)])
    assert code == 0, err
    assert "full model (113 states)" in out
    assert "human_C is right" in out
    assert _supports(out)[0] == {"tA_C_1"}


@pytest.mark.parametrize(
    ("args", "hint"),
    [(["-t", "A", "--anywhere"], "--anywhere"), (["-t", "A", "-p", "Q"], "--perspective")],
)
def test_anywhere_needs_full_and_the_perspective_must_exist(args, hint):
    code, _, err = run_cli(["trace", "sample", "--no-policy", *args])
    assert code == 2 and hint in err
