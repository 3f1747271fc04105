"""`--location-observations` on the commands: `simulate` and `trace` see (move, cell)
labels, and a team without a model refuses the flag."""

from __future__ import annotations

from helpers import run_cli


def test_location_observations_in_simulate_and_trace(solver_binary) -> None:
    """`simulate --location-observations` and `trace --location-observations` see
    (move, cell) labels; a team without a model refuses the flag."""
    base = ["--pomdp-solve", str(solver_binary)]
    code, out, err = run_cli(
        [
            *("simulate", "sample", "--team", "ate-d", "--episodes", "2", "--trace"),
            *("--location-observations", *base),
        ]
    )
    assert code == 0, err
    assert "location observations" in out
    assert "saw right_r2c3" in out or "saw left_r2c1" in out
    code, out, err = run_cli(["simulate", "sample", "--team", "random", "--location-observations"])
    assert code == 2
    assert "ATE teams only" in err
    code, out, err = run_cli(["trace", "sample", "--task", "A", "--location-observations", *base])
    assert code == 0, err
    assert "saw left_r2c1" in out
