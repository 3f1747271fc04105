"""What the tests share besides fixtures (those are in conftest.py).

- Inputs: the project's own problems and bad files under tests/data, and the optional
  reference corpus (the original pomdp-solve 5.5's problems and outputs). Tests marked
  `reference` compare with it; they run when it is found ($ATEPOMDP_REFERENCE, else
  ../shared/reference beside the clone) and are left out, with one line saying so, when it
  is not (see conftest.py).
- `shipped_behaviours(name)`: a shipped layout's learned behaviours, learned once per run.
- `HandBuiltAte`: the ATE-POMDP of figure 3.3 built by hand from the dissertation's
  definition, independently of `atepomdp.ate`.
- `run_cli(args)`: the `atepomdp` command run in this process as the console script runs it.
- `run_cli_process(args)`: the same in a process of its own (signals, workers, exit).
- `load_script(name)`: one of the project's scripts as a module.
- `run_solver(argv, cwd)`: the vendored pomdp-solve binary run directly.
- Truths worked out in numpy, knowing nothing of the solver, that its output is checked
  against: `Expectimax` (the brute-force value of a belief), `backup` (one exact Bellman
  backup of a set of vectors), `witness_margins`, `assert_pg_backups`.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import os
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import ModuleType

import numpy as np

from atepomdp import layouts
from atepomdp.behaviours import Behaviours, learn_behaviours
from atepomdp.layouts import Layout
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.pomdp.policy import IMPOSSIBLE, AlphaVectors, PolicyGraphFile

# --------------------------------------------------------------------------- the inputs

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
PROBLEMS = DATA / "problems"  # written by atepomdp.examples; a test regenerates them
BAD_POMDP = DATA / "bad_pomdp"  # each file's first line: `# expect LINE:COL message-part`
SOLVER = REPO / "vendor" / "pomdp-solve" / "build" / "pomdp-solve"
SOLVER_ASAN = REPO / "vendor" / "pomdp-solve" / "build" / "pomdp-solve-asan"

REFERENCE_ENV = "ATEPOMDP_REFERENCE"
REFERENCE_BESIDE = REPO.parent / "shared" / "reference"


def find_reference() -> Path | None:
    """The reference folder: $ATEPOMDP_REFERENCE when set, else ../shared/reference if it
    exists, else None."""
    named = os.environ.get(REFERENCE_ENV)
    if named:
        return Path(named).expanduser()
    return REFERENCE_BESIDE if REFERENCE_BESIDE.is_dir() else None


REFERENCE = find_reference()


def reference_files(pattern: str) -> list[Path]:
    """The reference corpus's files matching a glob pattern (none when it is absent), for
    parametrising reference tests at import time."""
    return sorted(REFERENCE.glob(pattern)) if REFERENCE is not None else []


def problem(name: str) -> Path:
    """One of the project's own problem files, by name without `.POMDP`."""
    return PROBLEMS / f"{name}.POMDP"


def problem_files() -> list[Path]:
    """Every problem file of the project's own."""
    return sorted(PROBLEMS.glob("*.POMDP"))


def bad_files() -> list[Path]:
    """Every malformed file of the project's own."""
    return sorted(BAD_POMDP.glob("*.POMDP"))


@cache
def shipped_behaviours(name: str) -> Behaviours:
    """The learned behaviours of a shipped layout, learned once per test run (learning is
    deterministic, and nothing changes a `Behaviours` once made)."""
    return learn_behaviours(layouts.load(name))


# --------------------------------------------------------------------------- a model by hand


#: The three trajectories of the dissertation's figure 3.3 (one perspective, P), chosen to
#: satisfy every count §4.1 states for figures 4.1 and 4.2.
FIG_3_3 = {
    "X": ["up", "up", "right", "down", "right", "right", "collect"],
    "Y": ["up", "up", "left", "up", "right", "left", "collect"],
    "Z": ["left", "up", "right", "up", "right", "down", "collect"],
}


@dataclass(frozen=True)
class _Trajectory:
    """A trajectory as `HandBuiltAte` needs it: its task and move labels."""

    task: str
    labels: list[str]
    perspective: str = "P"

    def __len__(self) -> int:
        return len(self.labels)


class HandBuiltAte:
    """An ATE-POMDP (D) built by hand from the dissertation's definition, with the AteModel
    state map (the model of one perspective, P)."""

    full = False
    perspective = "P"
    perspectives = ["P"]  # noqa: RUF012

    def __init__(self, trajectories: dict[str, list[str]]) -> None:
        self.trajectories = [_Trajectory(t, m) for t, m in sorted(trajectories.items())]
        self.tasks = [t.task for t in self.trajectories]
        states: list[str] = []
        self._index: dict[tuple[str, int], int] = {}
        for i, t in enumerate(self.trajectories, start=1):
            for k in range(len(t) + 1):
                self._index[(t.task, k)] = len(states)
                states.append(f"t{i}_{t.task}_{k}")
        self.terminal = len(states)
        states.append("terminal")
        moves = sorted({m for t in self.trajectories for m in t.labels})
        observations = [*moves, "none"]
        actions = ["wait", *(f"human_{t}" for t in self.tasks)]
        n, na, nz = len(states), len(actions), len(observations)
        T = np.zeros((na, n, n))
        O = np.zeros((na, n, nz))  # noqa: E741
        R = np.zeros((na, n))
        T[:, self.terminal, self.terminal] = 1.0
        T[1:, :, self.terminal] = 1.0
        O[:, :, nz - 1] = 1.0
        for t in self.trajectories:
            for k in range(len(t) + 1):
                s = self._index[(t.task, k)]
                nxt = self._index[(t.task, k + 1)] if k < len(t) else self.terminal
                T[0, s, nxt] = 1.0
                R[0, s] = -1.0
                for a, task in enumerate(self.tasks, start=1):
                    R[a, s] = 100.0 if task == t.task else -100.0
                if k >= 1:
                    O[:, s] = 0.0
                    O[:, s, observations.index(t.labels[k - 1])] = 1.0
        start = np.zeros(n)
        start[: self.terminal] = 1.0 / self.terminal
        self.pomdp = TabularPOMDP(states, actions, observations, T, O, R, 1.0, start)
        self.pomdp.validate()

    def state(self, task: str, k: int, perspective: str | None = None) -> int:
        """The index of the state k steps into the trajectory of ``task``."""
        return self._index[(task, k)]


# --------------------------------------------------------------------------- running things


class _Terminal(io.TextIOWrapper):
    """A captured stream that says it is a terminal (as progress output looks for)."""

    def isatty(self) -> bool:
        return True


def run_cli(args: Sequence[str], terminal: bool = False) -> tuple[int, str, str]:
    """Run `atepomdp ARGS` in this process through the console script's entry point
    (`atepomdp.cli.main`, with its error handling): the exit status, stdout and stderr.
    ``terminal`` makes stderr look like a terminal (where commands show progress)."""
    from atepomdp.cli import main

    buffers = io.BytesIO(), io.BytesIO()
    out = io.TextIOWrapper(buffers[0], encoding="utf-8", write_through=True)
    err = (_Terminal if terminal else io.TextIOWrapper)(
        buffers[1], encoding="utf-8", write_through=True
    )
    code: int | str | None = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(list(args))
        except SystemExit as done:
            code = done.code
        else:
            raise AssertionError("the entry point returned instead of exiting")
    stdout, stderr = (b.getvalue().decode("utf-8") for b in buffers)
    return int(code or 0), stdout, stderr


def run_cli_process(
    args: Sequence[str],
    cwd: Path | None = None,
    env: dict[str, str] | None = None,
    timeout: float = 300,
) -> subprocess.CompletedProcess[str]:
    """`atepomdp ARGS` in a process of its own, for what only a real process shows: signals,
    worker processes, the interpreter's own exit; stdout and stderr captured."""
    return subprocess.run(
        [sys.executable, "-m", "atepomdp", *args],
        cwd=cwd,
        env={**os.environ, **(env or {})},
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def alive(pid: int) -> bool:
    """Whether a process of this id runs (a zombie does not count); Linux only."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def children_named(name: str) -> list[int]:
    """The ids of this process's running children whose program is ``name``; Linux only."""
    found = []
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            stat = Path(entry.path, "stat").read_text()
        except OSError:
            continue
        program, rest = stat[stat.index("(") + 1 : stat.rindex(")")], stat[stat.rindex(")") + 2 :]
        state, parent = rest.split()[:2]
        if program == name and int(parent) == os.getpid() and state != "Z":
            found.append(int(entry.name))
    return found


def run_solver(argv: list[str], cwd: Path) -> tuple[subprocess.CompletedProcess[str], float]:
    """Run the solver binary, returning the finished process and its wall time."""
    start = time.perf_counter()
    proc = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=600)
    return proc, time.perf_counter() - start


def load_script(name: str) -> ModuleType:
    """scripts/NAME.py as a module (its functions are tested, its main is not run); the
    scripts import each other by name, as they do when run, so their folder is on the path
    (last, so that it shadows nothing)."""
    if str(REPO / "scripts") not in sys.path:
        sys.path.append(str(REPO / "scripts"))
    path = REPO / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"scripts_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def person_actions(trace: Sequence[str]) -> list[str]:
    """The actions a participant takes to do what the simulated person of a ``--trace``
    did: the task it selected (``-> A``), the move it made, or ``warn`` / ``idle``."""
    actions = []
    for line in trace:
        if "|" not in line:
            continue  # the closing line
        person = line.split("|")[1].split(":", 1)[1].split()
        kind = person[0]
        if kind == "think":
            actions.append(person[2])
        elif kind == "act":
            actions.append(person[1].rstrip(":"))
        else:
            actions.append(kind)
    return actions


def toward(cell: tuple[int, int], goal: tuple[int, int]) -> str:
    """The participants' way in the play tests: the vertical leg first, then the
    horizontal, then ``collect`` on the goal."""
    (row, col), (goal_row, goal_col) = cell, goal
    if row != goal_row:
        return "down" if goal_row > row else "up"
    if col != goal_col:
        return "right" if goal_col > col else "left"
    return "collect"


def finish(session: object) -> None:
    """Play a `PlaySession`'s episode to its end: the first task offered, then `toward`
    its object; warn and idle when the loop says."""
    episode = session.episode  # type: ignore[attr-defined]
    body = session.participant.body  # type: ignore[attr-defined]
    while not episode.done:
        if session.turn() != "act":  # type: ignore[attr-defined]
            session.act(session.options()[0])  # type: ignore[attr-defined]
        else:
            session.act(toward(body.cell, episode.world.layout.objects[body.task]))  # type: ignore[attr-defined]


def record_session(sample: object, path: Path, episodes: int, **config: object) -> object:
    """A `PlaySession` of ``config`` on Sample played to its end with `finish`, each
    episode recorded in ``path``."""
    from atepomdp.play.record import append_record
    from atepomdp.play.session import PlaySession
    from atepomdp.simulation.loop import SimulationConfig

    layout, behaviours = sample  # type: ignore[misc]
    session = PlaySession(
        layout,
        SimulationConfig(episodes=episodes, **config),  # type: ignore[arg-type]
        behaviours,
        on_record=lambda record: append_record(path, record),
    )
    for episode in range(episodes):
        finish(session)
        if episode < episodes - 1:
            session.next_episode()
    return session


def vertical_first(layout: Layout, place: str, task: str) -> tuple[str, ...]:
    """The way that walks the vertical leg first, then the horizontal, then collects."""
    (row, col), (goal_row, goal_col) = layout.cell_of(place), layout.objects[task]
    vertical = ["down" if goal_row > row else "up"] * abs(goal_row - row)
    horizontal = ["right" if goal_col > col else "left"] * abs(goal_col - col)
    return (*vertical, *horizontal, "collect")


def play_walking(
    sample: object,
    path: Path,
    way: Callable[[str, str], Sequence[str]],
    episodes: int,
    seed: int = 0,
    team: str = "distance",
) -> object:
    """A recorded `PlaySession` whose person walks ``way(place, task)`` to the first free
    task, each episode appended to ``path``."""
    from atepomdp.play.record import append_record
    from atepomdp.play.session import PlaySession
    from atepomdp.simulation.loop import SimulationConfig

    layout, behaviours = sample  # type: ignore[misc]
    config = SimulationConfig(team=team, episodes=episodes, seed=seed)
    session = PlaySession(layout, config, behaviours, on_record=lambda r: append_record(path, r))
    for episode in range(episodes):
        place, moves = session.episode.start, []
        while not session.episode.done:
            turn = session.turn()
            if turn == "think":
                task = session.options()[0]
                moves = list(way(place, task))
                session.act(task)
            elif turn == "act":
                move = moves.pop(0)
                session.act(move)
                if move == "collect":
                    place = session.participant.body.place
            else:
                session.act(turn)
        if episode < episodes - 1:
            session.next_episode()
    return session


class PlayServerProcess:
    """`atepomdp play ARGS --port 0` in a process of its own, its address read from the
    line it prints; `post`/`get` talk to it; `kill` sends a signal; stopped on exit."""

    def __init__(self, args: Sequence[str], env: dict[str, str] | None = None) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "atepomdp", "play", *args, "--port", "0"],
            env={**os.environ, **(env or {})},
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert self.process.stdout is not None
        line = self.process.stdout.readline()
        while line and "http://" not in line and not line.startswith("Error"):
            line = self.process.stdout.readline()  # what it says before its address
        if "http://" not in line:
            self.process.kill()
            _, err = self.process.communicate(timeout=30)
            raise AssertionError(f"the play server did not start: {line!r} {err!r}")
        self.url = line[line.index("http://") :].split()[0]

    def request(self, path: str, body: dict[str, object] | None = None) -> dict[str, object]:
        """GET (no body) or POST ``path``; the JSON answer (an error's too)."""
        import json
        import urllib.error
        import urllib.request

        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(
            self.url.rstrip("/") + path, data=data, headers={"Content-Type": "application/json"}
        )
        try:
            with urllib.request.urlopen(request, timeout=120) as answer:
                return json.loads(answer.read())  # type: ignore[no-any-return]
        except urllib.error.HTTPError as error:
            return {"status": error.code, **json.loads(error.read())}

    def act(self, action: str) -> dict[str, object]:
        """One step with ``action`` at the step the server is at."""
        state = self.request("/state")
        return self.request("/act", {"action": action, "t": state["t"]})

    def kill(self, signum: int) -> None:
        """Send ``signum`` and wait for the process to end."""
        self.process.send_signal(signum)
        self.process.wait(timeout=60)

    def __enter__(self) -> PlayServerProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.process.poll() is None:
            self.process.kill()
        self.process.communicate(timeout=60)


# --------------------------------------------------------------------------- values by numpy

SEED = 20261212


class Expectimax:
    """The brute-force value of a belief over a finite horizon, by recursion over every
    action and observation; it knows nothing of alpha vectors:

        Q_h(b, a) = b·R_a + γ Σ_z V_{h−1}(b T_a diag O_az),   V_h(b) = max_a Q_h(b, a),   V_0 = 0.

    Beliefs need not be normalised: V is positively homogeneous, so P(z | b, a)
    V(b_a^z) is V of the unnormalised successor b T_a diag O_az. A batch of beliefs is
    valued at once, each branch once for every belief that reaches it (a branch no belief
    reaches is skipped). The value of a single belief is memoised by its normalised form,
    so evaluating beliefs one by one shares the branches they have in common (what makes
    the large deterministic ATE models cheap).
    """

    def __init__(self, model: TabularPOMDP) -> None:
        self.T = np.asarray(model.T, dtype=float)
        self.O = np.asarray(model.O, dtype=float)
        self.R = np.asarray(model.R, dtype=float)
        self.discount = float(model.discount)
        self.n_states = self.T.shape[1]
        self._memo: dict[tuple[bytes, int], float] = {}

    def values(self, beliefs: np.ndarray, horizon: int) -> np.ndarray:
        """V_horizon of each row of ``beliefs`` (or of one belief), as an array."""
        return self._value(np.atleast_2d(np.asarray(beliefs, dtype=float)), horizon)

    def value(self, belief: np.ndarray, horizon: int) -> float:
        """V_horizon of one belief."""
        return float(self.values(belief, horizon)[0])

    def q_values(self, beliefs: np.ndarray, horizon: int) -> np.ndarray:
        """Q_horizon of each row of ``beliefs`` and each action, shape (N, A)."""
        B = np.atleast_2d(np.asarray(beliefs, dtype=float))
        if horizon == 0:
            return np.zeros((len(B), len(self.R)))
        return self._q(B, horizon)

    def _value(self, B: np.ndarray, h: int) -> np.ndarray:
        """V_h of a batch (N, S) of unnormalised beliefs."""
        if h == 0:
            return np.zeros(len(B))
        if len(B) == 1:  # memoised by the normalised belief
            total = float(B[0].sum())
            normal = B[0] / total
            key = (np.round(normal, 12).tobytes(), h)
            if key not in self._memo:
                self._memo[key] = float(self._q(normal[None, :], h).max())
            return np.array([total * self._memo[key]])
        support = np.flatnonzero(B.any(axis=0))
        if len(support) == 1:  # every belief on one state s: V(c e_s) = c V(e_s)
            return B[:, support[0]] * self._value(np.eye(1, self.n_states, support[0]), h)[0]
        return self._q(B, h).max(axis=1)

    def _q(self, B: np.ndarray, h: int) -> np.ndarray:
        """Q_h (N, A) of a batch of unnormalised beliefs (h ≥ 1), on their support only."""
        support = np.flatnonzero(B.any(axis=0))
        B = B[:, support]
        q = B @ self.R[:, support].T
        if h > 1:
            reached = B @ self.T[:, support]  # (A, N, S')
            children = reached[..., None] * self.O[:, None, :, :]  # (A, N, S', Z)
            seen = children.any(axis=2)  # (A, N, Z)
            for a, z in zip(*np.nonzero(seen.any(axis=1)), strict=True):
                rows = seen[a, :, z]
                if rows.all():  # a view (the one-belief case, and whole batches)
                    q[:, a] += self.discount * self._value(children[a, :, :, z], h - 1)
                else:
                    q[rows, a] += self.discount * self._value(children[a, rows, :, z], h - 1)
        return q


def sample_beliefs(n_states: int, count: int = 2000, seed: int = SEED) -> np.ndarray:
    """The simplex corners, the uniform belief and `count` seeded random beliefs: half
    dense, half on random supports (the shapes beliefs take after a few observations)."""
    rng = np.random.default_rng(seed)
    dense = rng.dirichlet(np.ones(n_states), size=count // 2)
    sparse = rng.dirichlet(np.ones(n_states), size=count - count // 2)
    sparse *= rng.random(sparse.shape) < 0.4
    sparse[sparse.sum(axis=1) == 0, 0] = 1.0
    sparse /= sparse.sum(axis=1, keepdims=True)
    return np.vstack([np.eye(n_states), np.full(n_states, 1.0 / n_states), dense, sparse])


def backup(
    model: TabularPOMDP, x: np.ndarray, prev: np.ndarray | None, discount: float | None = None
) -> np.ndarray:
    """One exact Bellman backup of a set of vectors at the rows of x (unnormalised
    beliefs): max_a [x·R_a + γ Σ_z max_k (x T_a diag O_az)·prev_k]; prev None is the zero
    value function (the solver's epoch 0 without terminal values)."""
    gamma = model.discount if discount is None else discount
    best = np.full(len(x), -np.inf)
    for a in range(model.n_actions):
        value = x @ model.R[a]
        if prev is not None:
            reached = x @ model.T[a]  # (N, S'): mass arriving in each end state
            for z in range(model.n_observations):
                succ = reached * model.O[a][:, z]
                value = value + gamma * (succ @ prev.T).max(axis=1)
        best = np.maximum(best, value)
    return best


def relative_error(values: np.ndarray, truth: np.ndarray) -> float:
    """max |values - truth| / max(1, |truth|)."""
    return float(np.max(np.abs(values - truth) / np.maximum(1.0, np.abs(truth))))


def assert_values(values: np.ndarray, truth: np.ndarray, label: str, rtol: float = 1e-9) -> None:
    """Values equal the truth within rtol, relative to max(1, |truth|)."""
    worst = relative_error(values, truth)
    assert worst <= rtol, f"{label}: off by {worst:.3g} (relative)"


def assert_same_values(
    ours: AlphaVectors, theirs: AlphaVectors, label: str, rtol: float = 1e-6
) -> None:
    """Same number of vectors, and the same values at the corners and 2000 seeded beliefs."""
    assert ours.n_states == theirs.n_states, label
    assert len(ours.vectors) == len(theirs.vectors), (
        f"{label}: {len(ours.vectors)} vectors, the other set has {len(theirs.vectors)}"
    )
    beliefs = sample_beliefs(ours.n_states)
    assert_values(ours.values(beliefs), theirs.values(beliefs), label, rtol)


def witness_margins(vectors: np.ndarray) -> np.ndarray:
    """For each vector, max over beliefs b of (α_i·b − max_{j≠i} α_j·b), found by an LP
    (scipy's HiGHS) and recomputed from the LP's belief (clipped to the simplex), so the
    LP's own tolerances cannot make a vector look useful. A lone vector's margin is +inf."""
    from scipy.optimize import linprog

    k, n = vectors.shape
    if k == 1:
        return np.array([np.inf])
    margins = np.empty(k)
    c = np.zeros(n + 1)
    c[-1] = -1.0  # maximise the margin
    a_eq = np.append(np.ones(n), 0.0)[None, :]
    bounds = [(0.0, 1.0)] * n + [(None, None)]
    for i in range(k):
        others = np.delete(vectors, i, axis=0)
        a_ub = np.hstack([others - vectors[i], np.ones((k - 1, 1))])
        res = linprog(c, A_ub=a_ub, b_ub=np.zeros(k - 1), A_eq=a_eq, b_eq=[1.0], bounds=bounds)
        assert res.status == 0, f"vector {i}: the witness LP failed ({res.message})"
        b = np.clip(res.x[:n], 0.0, None)
        b /= b.sum()
        margins[i] = vectors[i] @ b - (others @ b).max()
    return margins


def impossible_observations(model: TabularPOMDP) -> np.ndarray:
    """(A, Z): True where observation z follows action a from no state at all."""
    return np.einsum("ast,atz->asz", model.T, model.O).max(axis=1) == 0


def assert_pg_backups(
    model: TabularPOMDP,
    alpha: AlphaVectors,
    pg: PolicyGraphFile,
    prev: AlphaVectors | None,
    discount: float | None = None,
) -> None:
    """The `.pg` has a node per vector with its action; `-` exactly where the observation
    cannot follow the action from any state; each vector is R_a + γ Σ_z T_a O_az
    prev[next_z] (prev: the set the successors index, the previous epoch's; None when it
    is not known, to check the structure alone)."""
    gamma = model.discount if discount is None else discount
    n_vec = len(alpha.vectors)
    assert list(pg.nodes) == list(range(n_vec))
    assert np.array_equal(pg.actions, alpha.actions)
    assert pg.successors.shape == (n_vec, model.n_observations)
    impossible = pg.successors == IMPOSSIBLE
    assert np.array_equal(impossible, impossible_observations(model)[pg.actions])
    assert np.all((pg.successors >= 0) | impossible)
    if prev is None:
        return
    assert np.all(pg.successors[~impossible] < len(prev.vectors))
    for i in range(n_vec):
        a = pg.actions[i]
        expect = model.R[a].astype(float).copy()
        for z in range(model.n_observations):
            if pg.successors[i, z] != IMPOSSIBLE:
                nxt = prev.vectors[pg.successors[i, z]]
                expect += gamma * model.T[a] @ (model.O[a][:, z] * nxt)
        assert np.allclose(alpha.vectors[i], expect, rtol=1e-9, atol=1e-9), f"node {i}"
