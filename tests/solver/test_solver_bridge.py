"""The Python bridge to pomdp-solve.

Two halves. The plumbing (command line, run folder, failures, the original's quirks, the
deadline) runs against small fake solvers written here, which behave like the original
pomdp-solve in the ways the bridge must survive: options it ignores, exit 0 without output,
SIGINT finishing an epoch; they answer with the vendored solver's own tiger solution. The
results run the vendored binary through the bridge on our problems and check them against
numpy (brute force, backups); the optional reference suite compares them with the original
pomdp-solve's `.alpha` files at the simplex corners and 2000 seeded beliefs.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from helpers import Expectimax, assert_same_values, assert_values, problem, sample_beliefs

import atepomdp.solver.binary
from atepomdp.errors import LocatedError, SolverError, SolverOptionError, SolverTimeLimit
from atepomdp.formats.alpha import read_alpha
from atepomdp.pomdp.examples import tiger
from atepomdp.solver import process
from atepomdp.solver.binary import find_binary
from atepomdp.solver.pomdpsolve import PomdpSolve
from atepomdp.solver.process import EpochStat, parse_epochs

#: A fake pomdp-solve that behaves like the original in the ways the bridge must survive
#: ($FAKE_MODE: ok, silent-failure, fail, sigint, hang) and logs each call to $FAKE_LOG.
FAKE = """if os.environ.get("FAKE_LOG"):
    with open(os.environ["FAKE_LOG"], "a") as log:
        inputs = {n: open(n).read() for n in sorted(os.listdir("."))
                  if os.path.isfile(n) and not n.startswith(".") and "-h" not in args}
        log.write(json.dumps({"args": args, "cwd": os.getcwd(), "inputs": inputs}) + "\\n")
if "-h" in args:
    print(os.environ.get("FAKE_HELP", "Usage: pomdp-solve -pomdp FILE -o PREFIX -method M"))
    sys.exit(1)
mode = os.environ.get("FAKE_MODE", "ok")
if mode == "ok":
    print(" //****************\\\\\\\\\\ntime_limit = 0", flush=True)
    print("Epoch: 1...3 vectors in 0.00 secs. (0.00 total) (err=inf)", flush=True)
    print("Epoch: 2...Belief: [0.5 0.5]\\nAlphas:\\na=0 : [-1 -1]", flush=True)
    print("9 vectors in 0.25 secs. (0.25 total) (err=1.50e-01)", flush=True)
    answer()
elif mode == "silent-failure":
    print("(Parser<yyparse>) ERROR:   line 5: Syntax error.")
elif mode == "fail":
    sys.stderr.write("m.POMDP:3:7: unknown state 'foo'\\n")
    sys.exit(2)
elif mode == "sigint":
    def finish(*_):
        answer()
        sys.exit(0)
    signal.signal(signal.SIGINT, finish)
    print("Epoch: 1...3 vectors in 0.00 secs.", flush=True)
    time.sleep(60)
elif mode == "hang":
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    time.sleep(60)
"""


@pytest.fixture
def fake(fake_solver, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fake pomdp-solve that logs its calls and answers with the vendored solver's
    converged tiger files."""
    monkeypatch.setenv("FAKE_LOG", str(tmp_path / "calls.jsonl"))
    monkeypatch.delenv("FAKE_MODE", raising=False)
    return fake_solver(FAKE)


def calls(fake: Path) -> list[dict]:
    """What the fake solver saw, one record per run."""
    log = fake.parent / "calls.jsonl"
    return [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []


def tiger_file() -> Path:
    """Our tiger problem (discount 0.75)."""
    return problem("tiger")


def fake_vectors(tiger_solution: Path) -> int:
    """How many vectors the fake's answer holds."""
    return len(read_alpha(f"{tiger_solution}.alpha").vectors)


# ---------------------------------------------------------------- plumbing (fake solvers)


def test_command_line_run_folder_and_result(
    fake: Path, tiger_solution: Path, tmp_path: Path
) -> None:
    before = sorted(os.listdir(Path.cwd()))
    seen: list[EpochStat] = []
    solver = PomdpSolve(
        "incprune",
        horizon=5,
        binary=fake,
        discount=0.95,
        epsilon=1e-6,
        stop_criteria="exact",
        save_all=False,
        fg_points=50,
    )
    solution = solver.solve(tiger_file(), progress=seen.append)
    (call,) = calls(fake)
    assert call["args"] == [
        "-pomdp",
        "m.POMDP",
        "-o",
        "out",
        "-method",
        "incprune",
        "-horizon",
        "5",
        "-discount",
        "0.95",
        "-epsilon",
        "1e-06",
        "-stop_criteria",
        "exact",
        "-save_all",
        "true",  # a horizon run's controller needs every epoch's .pg
        "-fg_points",
        "50",
    ]
    assert PomdpSolve(horizon=5, save_all=False, controller=False).arguments()[-2:] == [
        "-save_all",
        "false",
    ]
    assert call["inputs"]["m.POMDP"] == tiger_file().read_text()
    assert not Path(call["cwd"]).exists()  # the run folder is gone
    assert sorted(os.listdir(Path.cwd())) == before  # nothing left where we stand
    # the grid method's split epoch line is still one epoch
    assert solution.epochs == [EpochStat(1, 3, 0.0, float("inf")), EpochStat(2, 9, 0.25, 0.15)]
    assert seen == solution.epochs
    n = fake_vectors(tiger_solution)
    assert len(solution.policy) == n
    assert solution.policy.action_names == ["listen", "open-left", "open-right"]
    assert solution.graph is not None and len(solution.graph) == n
    assert solution.graph.observation_names == ["tiger-left", "tiger-right"]
    assert solution.converged and not solution.time_limited
    assert solution.wall_time > 0
    assert solution.options["discount"] == 0.95 and solution.options["horizon"] == 5
    written = solution.write(tmp_path / "copy")
    assert [p.name for p in written] == ["copy.alpha", "copy.pg"]
    for suffix in ("alpha", "pg"):
        answer = Path(f"{tiger_solution}.{suffix}").read_text()
        assert (tmp_path / f"copy.{suffix}").read_text() == answer


def test_tabular_model_is_written_for_the_solver(fake: Path) -> None:
    solution = PomdpSolve(binary=fake).solve(tiger())
    (call,) = calls(fake)
    text = call["inputs"]["m.POMDP"]
    assert "discount: 0.75" in text and "listen" in text
    assert solution.policy.n_states == 2


def test_original_exit_zero_without_output_is_an_error(
    fake: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("FAKE_MODE", "silent-failure")
    with pytest.raises(SolverError, match=r"wrote no \.alpha.*line 5: Syntax error") as caught:
        PomdpSolve(binary=fake).solve(tiger_file())
    assert caught.value.returncode == 0


def test_failure_carries_the_solvers_message_with_our_file_name(
    fake: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("FAKE_MODE", "fail")
    path = tiger_file()
    with pytest.raises(SolverError, match=r"exit 2") as caught:
        PomdpSolve(binary=fake).solve(path)
    assert f"{path}:3:7: unknown state 'foo'" in str(caught.value)
    assert caught.value.returncode == 2
    assert "unknown state" in caught.value.stderr


def test_time_limit_deadline_interrupts_a_solver_that_ignores_it(
    fake: Path, tiger_solution: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("FAKE_MODE", "sigint")
    monkeypatch.setattr(process, "GRACE_FACTOR", 0.0)
    monkeypatch.setattr(process, "GRACE_SECONDS", 2.0)
    solution = PomdpSolve(binary=fake, time_limit=0.5).solve(tiger_file())
    assert solution.time_limited and not solution.converged
    assert len(solution.policy) == fake_vectors(tiger_solution)
    assert calls(fake)[0]["args"][-2:] == ["-time_limit", "0.5"]


@pytest.mark.slow
def test_a_solver_that_will_not_stop_is_killed(fake: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FAKE_MODE", "hang")
    monkeypatch.setattr(process, "GRACE_FACTOR", 0.0)
    monkeypatch.setattr(process, "GRACE_SECONDS", 1.5)
    with pytest.raises(SolverError, match="killed"):
        PomdpSolve(binary=fake, time_limit=0.5).solve(tiger_file())


def test_fg_beliefs_written_and_passed_when_the_binary_has_it(
    fake: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("FAKE_HELP", "-fg_beliefs FILE   seed the grid with these beliefs")
    atepomdp.solver.binary._HELP_CACHE.clear()
    beliefs = np.array([[0.5, 0.5], [0.25, 0.75]])
    PomdpSolve("grid", binary=fake, fg_type="search", fg_beliefs=beliefs).solve(tiger_file())
    (run,) = [c for c in calls(fake) if "-h" not in c["args"]]
    assert run["args"][-4:] == ["-fg_type", "search", "-fg_beliefs", "b.belief"]
    rows = [[float(x) for x in line.split()] for line in run["inputs"]["b.belief"].splitlines()]
    np.testing.assert_array_equal(rows, beliefs)


def test_fg_beliefs_refused_for_the_original(fake: Path) -> None:
    atepomdp.solver.binary._HELP_CACHE.clear()
    with pytest.raises(SolverOptionError, match="extension"):
        PomdpSolve("grid", binary=fake, fg_beliefs=[[0.5, 0.5]]).solve(tiger_file())
    assert all("-h" in c["args"] for c in calls(fake))  # never ran a solve


@pytest.mark.parametrize("has_it", [True, False])
def test_time_limit_output_none_only_for_a_binary_that_has_it(
    fake: Path, monkeypatch: pytest.MonkeyPatch, has_it: bool
) -> None:
    """keep_time_limited=False with a time limit passes `-time_limit_output none` to a
    binary whose -h lists it, never to one that lacks it (the original); other runs never
    get it, and their command line (the cache key's view) is as before."""
    help_text = "-time_limit_output last|none" if has_it else "Usage: pomdp-solve -pomdp FILE"
    monkeypatch.setenv("FAKE_HELP", help_text)
    atepomdp.solver.binary._HELP_CACHE.clear()
    solver = PomdpSolve(binary=fake, time_limit=5)
    solver.solve(tiger_file(), keep_time_limited=False)
    solver.solve(tiger_file())
    PomdpSolve(binary=fake).solve(tiger_file(), keep_time_limited=False)
    runs = [c["args"] for c in calls(fake) if "-h" not in c["args"]]
    assert len(runs) == 3
    assert runs[0] == ([*solver.arguments(), "-time_limit_output", "none"] if has_it else runs[1])
    assert runs[1] == solver.arguments() and "-time_limit_output" not in runs[1]
    assert "-time_limit_output" not in runs[2]


def test_vendored_time_limited_run_without_files_is_a_time_limit(solver_binary: Path) -> None:
    """With the real binary on the 4x3 maze (its sets grow without end, so 0.3 s always
    runs out): keep_time_limited=False makes it write nothing, and that is still reported
    as SolverTimeLimit, not as a run that wrote no .alpha; kept, the same run is read."""
    pomdp = problem("maze-4x3")
    solver = PomdpSolve(binary=solver_binary, time_limit=0.3)
    with pytest.raises(SolverTimeLimit, match=r"0\.3 s time limit") as caught:
        solver.solve(pomdp, keep_time_limited=False)
    assert "time_limit_output = none" in caught.value.stdout
    assert "[-time_limit_output none: no solution files written.]" in caught.value.stdout
    kept = solver.solve(pomdp)
    assert kept.time_limited and kept.n_vectors > 0
    assert "time_limit_output = last" in kept.stdout and "Solution found" in kept.stdout


def test_fg_beliefs_of_the_wrong_size(fake: Path) -> None:
    with pytest.raises(SolverOptionError, match="3 entries, the model has 2 states"):
        PomdpSolve("grid", binary=fake, fg_beliefs=[[0.2, 0.3, 0.5]]).solve(tiger_file())


def test_terminal_values_are_copied_into_the_run(fake: Path, tiger_solution: Path) -> None:
    terminal = Path(f"{tiger_solution}.alpha")
    PomdpSolve(binary=fake, terminal_values=terminal).solve(tiger_file())
    PomdpSolve(binary=fake, terminal_values=read_alpha(terminal)).solve(tiger_file())
    first, second = calls(fake)
    assert first["inputs"]["t.alpha"] == terminal.read_text()
    assert read_alpha_text(second["inputs"]["t.alpha"], terminal)


def read_alpha_text(text: str, reference: Path) -> bool:
    """Whether an .alpha text holds the same vectors as a reference file."""
    values = [float(x) for x in text.split()]
    expected = read_alpha(reference)
    flat = np.concatenate(
        [[a, *v] for a, v in zip(expected.actions, expected.vectors, strict=True)]
    )
    return np.allclose(values, flat)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"method": "simplex"}, "'method': 'simplex' is not one of incprune"),
        ({"horizon": 0}, "'horizon': must be >= 1"),
        ({"horizon": 2.5}, "'horizon': expected an integer"),
        ({"discount": 1.5}, "'discount': must be <= 1"),
        ({"epsilon": -1}, "'epsilon': must be >= 0"),
        ({"stop_criteria": "never"}, "not one of exact, weak, bellman"),
        ({"time_limit": 0}, "'time_limit': must be > 0"),
        ({"save_all": "yes"}, "expected True or False"),
        ({"fg_type": "cube"}, "not one of simplex, pairwise, search, initial"),
        ({"fg_points": 0}, "'fg_points': must be >= 1"),
        ({"fg_beliefs": [[0.5, 0.6]]}, "sums to 1.1"),
        ({"fg_beliefs": [[-0.5, 1.5]]}, "non-negative"),
        ({"terminal_values": "/nonexistent.alpha"}, "no such file"),
        ({"max_vectors": 3}, "unknown pomdp-solve option 'max_vectors'"),
    ],
)
def test_bad_options_are_named(kwargs: dict, message: str) -> None:
    with pytest.raises(SolverOptionError, match=message):
        PomdpSolve(**kwargs)


def test_binary_selection(fake: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ATEPOMDP_POMDP_SOLVE", str(fake))
    assert find_binary() == fake.resolve()
    assert find_binary(fake) == fake.resolve()
    monkeypatch.setenv("ATEPOMDP_POMDP_SOLVE", str(tmp_path / "nope"))
    with pytest.raises(SolverError, match=r"ATEPOMDP_POMDP_SOLVE .*nope does not exist"):
        find_binary()
    with pytest.raises(SolverError, match=r"the given binary .*missing does not exist"):
        find_binary(tmp_path / "missing")
    monkeypatch.delenv("ATEPOMDP_POMDP_SOLVE")
    monkeypatch.setattr(
        atepomdp.solver.binary, "VENDORED_BINARY", tmp_path / "build" / "pomdp-solve"
    )
    with pytest.raises(SolverError, match="make solver"):
        find_binary()


def test_missing_model_file(fake: Path, tmp_path: Path) -> None:
    with pytest.raises(SolverError, match=r"no such \.POMDP file"):
        PomdpSolve(binary=fake).solve(tmp_path / "absent.POMDP")


def test_parse_epochs_of_the_vendored_stdout(solver_binary: Path) -> None:
    """The epochs read from a run's stdout: one per epoch, with the sizes of the sets the
    run wrote (save_all), and the grid's split lines read as whole epochs."""
    solution = PomdpSolve(horizon=10, save_all=True, binary=solver_binary).solve(tiger_file())
    assert [e.epoch for e in solution.epochs] == list(range(1, 11))
    assert [e.vectors for e in solution.epochs] == [len(a.vectors) for a in solution.epoch_alphas]
    again = parse_epochs(solution.stdout.splitlines())
    assert again == solution.epochs
    grid = PomdpSolve("grid", binary=solver_binary).solve(tiger_file())
    assert grid.converged and grid.epochs[-1].vectors == len(grid.policy)
    assert [e.epoch for e in grid.epochs] == list(range(1, len(grid.epochs) + 1))
    assert grid.epochs[-1].error is not None and grid.epochs[-1].error < grid.epochs[0].error


# ---------------------------------------------------------------- results (vendored binary)


def test_vendored_solver_on_a_tabular_model(solver_binary: Path) -> None:
    """Solving tiger() writes the file ours is and gets its solution; at horizon 5 the
    values are brute-force expectimax's."""
    from_model = PomdpSolve(horizon=5, binary=solver_binary).solve(tiger())
    from_file = PomdpSolve(horizon=5, binary=solver_binary).solve(tiger_file())
    assert from_model.files == from_file.files
    beliefs = sample_beliefs(2, count=300)
    assert_values(
        from_model.policy.value(beliefs), Expectimax(tiger()).values(beliefs, 5), "tiger h5"
    )
    assert from_model.epochs[-1] == from_file.epochs[-1] and from_model.epochs[-1].epoch == 5
    assert not from_model.converged


@pytest.mark.parametrize("name", ["tiger", "shuttle"])
def test_vendored_solver_save_all_and_terminal_values(solver_binary: Path, name: str) -> None:
    """save_all keeps one set per epoch, the last the final one; terminal values given as
    an AlphaVectors or a file start the run from there: 3 epochs on V_2 are V_5."""
    pomdp = problem(name)
    five = PomdpSolve(horizon=5, save_all=True, binary=solver_binary).solve(pomdp)
    assert len(five.epoch_alphas) == 5
    np.testing.assert_array_equal(five.epoch_alphas[-1].vectors, five.alpha.vectors)
    v2 = five.epoch_alphas[1]
    on_top = PomdpSolve(horizon=3, binary=solver_binary, terminal_values=v2).solve(pomdp)
    assert_same_values(on_top.alpha, five.alpha, f"{name}: 3 epochs on V_2", rtol=1e-9)


def test_malformed_file_is_a_located_error(fake: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.POMDP"
    bad.write_text(
        "discount: 0.9\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\nT: 0 : 0 : 7 1.0\n"
    )
    # the file is read before any solver runs: a located error naming the user's file
    with pytest.raises(LocatedError) as caught:
        PomdpSolve(binary=fake).solve(bad)
    assert (caught.value.file, caught.value.line) == (str(bad), 6)
    assert calls(fake) == []


def test_vendored_grid_seeded_with_beliefs_is_exact_there(solver_binary: Path) -> None:
    # with a horizon, a grid of every belief reachable from the seeds backs up exactly
    seeds = np.array([[0.5, 0.5], [0.85, 0.15]])
    grid = PomdpSolve(
        "grid", horizon=6, binary=solver_binary, fg_type="search", fg_beliefs=seeds
    ).solve(tiger_file())
    exact = PomdpSolve(horizon=6, binary=solver_binary).solve(tiger_file())
    np.testing.assert_allclose(
        grid.policy.value(seeds), exact.policy.value(seeds), rtol=0, atol=1e-9
    )


# ---------------------------------------------------------- the optional reference suite


@pytest.mark.reference
def test_parse_epochs_of_the_originals_stdout(reference_dir: Path) -> None:
    lines = (reference_dir / "out" / "tiger.aaai" / "incprune_h10.stdout").read_text()
    epochs = parse_epochs(lines.splitlines())
    assert [e.epoch for e in epochs] == list(range(1, 11))
    assert [e.vectors for e in epochs] == [3, 5, 9, 9, 15, 17, 21, 23, 29, 29]
    grid = (reference_dir / "out" / "tiger.aaai" / "grid.stdout").read_text()
    epochs = parse_epochs(grid.splitlines())
    assert len(epochs) == 80 and epochs[-1].vectors == 5
    assert epochs[-1].error == pytest.approx(1.46e-10)


@pytest.mark.reference
@pytest.mark.parametrize(
    ("name", "tag", "kwargs"),
    [
        ("tiger.aaai", "incprune", {}),
        ("tiger.aaai", "incprune_h10", {"horizon": 10}),
        ("tiger.aaai", "enum", {"method": "enum"}),
        ("1d", "incprune", {}),
        ("ejs2", "incprune_h10", {"horizon": 10}),
        ("4x3.95", "incprune_h5", {"horizon": 5}),
    ],
)
def test_vendored_solver_matches_the_original(
    solver_binary: Path, reference_dir: Path, name: str, tag: str, kwargs: dict
) -> None:
    solution = PomdpSolve(binary=solver_binary, **kwargs).solve(
        reference_dir / "problems" / f"{name}.POMDP"
    )
    expected = read_alpha(reference_dir / "out" / name / f"{tag}.alpha")
    assert_same_values(solution.alpha, expected, f"{name}/{tag}")
    assert solution.epochs, "no per-epoch progress parsed from the solver's stdout"
    assert solution.epochs[-1].vectors == len(expected.actions)
    if "horizon" in kwargs:
        assert solution.epochs[-1].epoch <= kwargs["horizon"]


@pytest.mark.reference
def test_our_tiger_solves_like_the_originals(solver_binary: Path, reference_dir: Path) -> None:
    """tiger() through the bridge at horizon 10 has the original's tiger.aaai values."""
    solution = PomdpSolve(horizon=10, binary=solver_binary).solve(tiger())
    expected = read_alpha(reference_dir / "out" / "tiger.aaai" / "incprune_h10.alpha")
    assert_same_values(solution.alpha, expected, "tiger h10")


@pytest.mark.reference
def test_vendored_solver_save_all_and_terminal_values_like_the_original(
    solver_binary: Path, reference_dir: Path
) -> None:
    out = reference_dir / "out"
    solution = PomdpSolve(horizon=3, save_all=True, binary=solver_binary).solve(
        reference_dir / "problems" / "tiger.aaai.POMDP"
    )
    assert len(solution.epoch_alphas) == 3
    for k, alpha in enumerate(solution.epoch_alphas, start=1):
        expected = read_alpha(out / "tiger.aaai" / f"incprune_h3_saveall.alpha{k}")
        assert_same_values(alpha, expected, f"epoch {k}")
    terminal = PomdpSolve(
        horizon=5,
        binary=solver_binary,
        terminal_values=reference_dir / "problems" / "ejs1.initial.alpha",
    )
    solved = terminal.solve(reference_dir / "problems" / "ejs1.POMDP")
    expected = read_alpha(out / "ejs1" / "incprune_term_h5.alpha")
    assert_same_values(solved.alpha, expected, "ejs1 from its terminal values")
