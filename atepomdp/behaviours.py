"""The person's task behaviours: goal-conditioned tabular Q-learning (Alg. 1).

For every perspective p (a start cell, or an object's cell once it is collected) and
every other object g, Q-learning learns, in the empty grid, how to walk from p to g and
collect it: ε-greedy episodes from p, learning rate α, discount γ, −1 per step and +10
for collecting g (which ends the episode). The greedy trajectory is then read off
from p; near-ties in Q (within `tie_tolerance`) go to the first move of `preference`
(default `left, right, up, down`, so the person moves horizontally first). A learned
trajectory that is not a shortest path is an error, never returned. Trajectories
stated in the layout file replace the learned ones.

The defaults suit the grid: moves are deterministic, so α = 1 (each update sets Q to
its one-step target, and equally good moves end with exactly equal values, so the
preference decides); Q starts optimistic (+10, the largest return), so the greedy agent
tries every move near its path before settling, and ε = 0.1 adds random exploration.
The default number of episodes per problem is 300, or 8 per cell on larger grids:
every shipped layout converges from about 150 on, for each of 40 seeds tried, and 300
gave the preferred shortest paths for all 50 seeds checked; grids up to 20x20 converge
with the scaled default. Learning grows with the cube of the cells or so (10x10: 0.5 s,
20x20: 4 s, 30x30: 25 s, 100x100: beyond 300 s), so a layout whose trajectories must be
learned may have at most `MAX_LEARNED_CELLS` cells (a `BehaviourError` says so); a larger
one can state its trajectories in the file.
"""

from __future__ import annotations

import functools
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from atepomdp.errors import BehaviourError
from atepomdp.gridworld import Cell, Move, manhattan, step
from atepomdp.layouts import Layout

_PREFERENCE = (Move.LEFT, Move.RIGHT, Move.UP, Move.DOWN)
#: the largest grid (in cells) whose trajectories are learned: 20x20, about 4 s
MAX_LEARNED_CELLS = 400


@dataclass(frozen=True)
class QLearningConfig:
    """The knobs of Alg. 1; the defaults converge on every shipped layout."""

    seed: int = 0
    episodes: int | None = None  # per (perspective, task); default: episodes_for(grid)
    alpha: float = 1.0
    gamma: float = 0.9
    epsilon: float = 0.1
    tie_tolerance: float = 1e-6
    preference: tuple[Move, ...] = _PREFERENCE
    step_reward: float = -1.0
    goal_reward: float = 10.0
    max_steps: int | None = None  # per episode; default 4 x the number of cells
    q_init: float = 10.0  # optimistic start: every untried move looks worth trying

    def episodes_for(self, n_cells: int) -> int:
        """Episodes per problem: as configured, else 300 or 8 per cell if that is more."""
        return self.episodes if self.episodes is not None else max(300, 8 * n_cells)

    def order(self) -> tuple[Move, ...]:
        """Every move in tie-breaking order: `preference`, then any left out (`collect`)."""
        rest = tuple(m for m in Move if m not in self.preference)
        return tuple(Move(m) for m in self.preference) + rest


@dataclass(frozen=True)
class Trajectory:
    """How the person does one task from one perspective: moves, ending with `collect`."""

    perspective: str
    task: str
    moves: tuple[Move, ...]
    cells: tuple[Cell, ...]  # cells[i]: where the person stands before moves[i]
    explicit: bool = False  # stated in the layout file rather than learned

    def __len__(self) -> int:
        return len(self.moves)

    @property
    def labels(self) -> list[str]:
        """The moves' names as in files: `["left", "left", "up", "up", "collect"]`."""
        return [m.label for m in self.moves]

    @property
    def end(self) -> Cell:
        """The cell where the object is collected."""
        return self.cells[-1]

    def __str__(self) -> str:
        return f"{self.perspective}->{self.task}: {' '.join(self.labels)}"


class Behaviours:
    """Every trajectory of one layout, keyed by (perspective, task)."""

    def __init__(
        self,
        layout: Layout,
        config: QLearningConfig,
        trajectories: dict[tuple[str, str], Trajectory],
    ) -> None:
        self.layout = layout
        self.config = config
        self._trajectories = dict(trajectories)

    def of(self, perspective: str, task: str) -> Trajectory:
        """The trajectory from `perspective` to object `task`."""
        try:
            return self._trajectories[(perspective, task)]
        except KeyError:
            self._check_perspective(perspective)
            known = ", ".join(t.task for t in self.from_perspective(perspective))
            raise BehaviourError(
                f"layout {self.layout.name!r} has no trajectory {perspective} -> {task} "
                f"(tasks from {perspective}: {known})"
            ) from None

    def from_perspective(self, perspective: str) -> list[Trajectory]:
        """The trajectories from one perspective, sorted by task name."""
        self._check_perspective(perspective)
        return sorted(
            (t for (p, _), t in self._trajectories.items() if p == perspective),
            key=lambda t: t.task,
        )

    def perspectives(self) -> list[str]:
        """The layout's perspectives, starts first."""
        return self.layout.perspectives()

    def __iter__(self) -> Iterator[Trajectory]:
        for p in self.perspectives():
            yield from self.from_perspective(p)

    def __len__(self) -> int:
        return len(self._trajectories)

    def _check_perspective(self, perspective: str) -> None:
        """`BehaviourError` naming the known perspectives if `perspective` is not one."""
        if perspective not in self.layout.perspectives():
            known = ", ".join(self.layout.perspectives())
            raise BehaviourError(
                f"layout {self.layout.name!r} has no perspective {perspective!r} (known: {known})"
            )


def learn_behaviours(layout: Layout, config: QLearningConfig | None = None) -> Behaviours:
    """Every (perspective, task) trajectory of `layout`: stated ones, the rest learned.

    Memoised in-process per (layout, config); the result is deterministic in the seed.

    Args:
        layout: the gridworld.
        config: Alg. 1's parameters (default `QLearningConfig()`).

    Returns:
        The trajectories by (perspective, task); BehaviourError when learning did not
        give a shortest path.
    """
    return _learn_cached(layout, config if config is not None else QLearningConfig())


@functools.lru_cache(maxsize=64)
def _learn_cached(layout: Layout, config: QLearningConfig) -> Behaviours:
    """The memoised body of `learn_behaviours`."""
    _check_config(config)
    pairs = [(p, g) for p in layout.perspectives() for g in layout.tasks if g != p]
    trajectories: dict[tuple[str, str], Trajectory] = {}
    for p, g in pairs:
        if (p, g) in layout.explicit:
            moves = layout.explicit[(p, g)]
            trajectories[(p, g)] = Trajectory(
                p, g, moves, walk_cells(layout, layout.cell_of(p), moves), explicit=True
            )
    learn = [(p, g) for p, g in pairs if (p, g) not in trajectories]
    cells = layout.n_rows * layout.n_cols
    if learn and cells > MAX_LEARNED_CELLS:
        raise BehaviourError(
            f"layout {layout.name!r} is {layout.n_rows}x{layout.n_cols} = {cells} cells: "
            f"Q-learning learns trajectories on grids of at most {MAX_LEARNED_CELLS} cells "
            "(20x20, about 4 s; larger ones take minutes to hours); state its "
            f"{len(learn)} trajectories in the layout file instead "
            f"(first: 'trajectory {learn[0][0]} {learn[0][1]}: ...')"
        )
    if learn:
        starts = [_index(layout, layout.cell_of(p)) for p, _ in learn]
        goals = [_index(layout, layout.objects[g]) for _, g in learn]
        q = q_learning(layout.n_rows, layout.n_cols, starts, goals, config)
        for k, (p, g) in enumerate(learn):
            moves = _greedy(layout, q[k], starts[k], goals[k], config)
            trajectories[(p, g)] = Trajectory(
                p, g, moves, walk_cells(layout, layout.cell_of(p), moves)
            )
            _check_shortest(layout, trajectories[(p, g)], config)
    return Behaviours(layout, config, {key: trajectories[key] for key in pairs})


def q_learning(
    n_rows: int,
    n_cols: int,
    starts: list[int],
    goals: list[int],
    config: QLearningConfig,
) -> np.ndarray:
    """Alg. 1 for a batch of (start, goal) problems on one grid; returns Q[k, cell, move].

    Problem k runs `config.episodes_for(cells)` ε-greedy episodes from cell `starts[k]`, each
    ending when goal `goals[k]` is collected (or after `max_steps`). The problems run
    in lock step so one numpy update serves all of them; each keeps its own episodes.
    """
    n_cells, n_moves = n_rows * n_cols, len(Move)
    k = len(starts)
    rng = np.random.default_rng(config.seed)
    # Internally column j is move order[j] (preference order), so a plain argmax breaks
    # exact ties by preference; Q is flat, row `problem * n_cells + cell`.
    order = np.array([int(m) for m in config.order()])
    nxt = transition_table(n_rows, n_cols)[:, order]  # (cell, column) -> next cell
    collect = int(np.flatnonzero(order == int(Move.COLLECT))[0])
    base = np.arange(k) * n_cells
    start = np.asarray(starts, dtype=np.int64)
    goal = np.asarray(goals, dtype=np.int64)
    max_steps = config.max_steps or 4 * n_cells
    episodes = config.episodes_for(n_cells)
    q = np.full((k * n_cells, n_moves), float(config.q_init))
    alpha, keep = config.alpha, 1 - config.alpha
    state = start.copy()
    episode = np.zeros(k, dtype=np.int64)
    steps = np.zeros(k, dtype=np.int64)
    active = np.ones(k, dtype=bool)
    block, t = 256, 256
    while active.any():
        if t == block:  # draw the ε-greedy coins in blocks: fewer calls, same stream
            explore_draws = rng.random((block, k)) < config.epsilon
            random_draws = rng.integers(0, n_moves, size=(block, k))
            t = 0
        row = base + state
        values = q[row]
        move = np.where(explore_draws[t], random_draws[t], values.argmax(axis=1))
        t += 1
        done = (move == collect) & (state == goal)
        after = nxt[state, move]
        future = q[base + after].max(axis=1)
        target = np.where(done, config.goal_reward, config.step_reward + config.gamma * future)
        old = values[np.arange(k), move]
        # (1 - α) Q + α target, exactly the target when α = 1 (so equal paths tie exactly)
        new = keep * old + alpha * target
        q[row[active], move[active]] = new[active]
        steps += 1
        over = done | (steps >= max_steps)
        episode += over & active
        state = np.where(over, start, after)
        steps[over] = 0
        active = episode < episodes
    out = np.empty((k, n_cells, n_moves))
    out[:, :, order] = q.reshape(k, n_cells, n_moves)
    return out


@functools.lru_cache(maxsize=16)
def transition_table(n_rows: int, n_cols: int) -> np.ndarray:
    """`table[cell, move]`: the cell index a move leads to (cells numbered row-major)."""
    table = np.empty((n_rows * n_cols, len(Move)), dtype=np.int64)
    for r in range(n_rows):
        for c in range(n_cols):
            for m in Move:
                to = step((r, c), m, n_rows, n_cols)
                table[r * n_cols + c, int(m)] = to[0] * n_cols + to[1]
    table.setflags(write=False)
    return table


def _greedy(
    layout: Layout, q: np.ndarray, start: int, goal: int, config: QLearningConfig
) -> tuple[Move, ...]:
    """Follow Q greedily from `start` until `collect`, near-ties to the preferred move."""
    nxt = transition_table(layout.n_rows, layout.n_cols)
    order = config.order()
    state, moves = start, []
    for _ in range(layout.n_rows * layout.n_cols + 1):
        values = q[state]
        best = values.max()
        move = next(m for m in order if values[int(m)] >= best - config.tie_tolerance)
        moves.append(move)
        if move is Move.COLLECT:
            if state != goal:
                break
            return tuple(moves)
        state = int(nxt[state, int(move)])
    return tuple(moves)  # not a trajectory to the goal: `_check_shortest` reports it


def _check_shortest(layout: Layout, trajectory: Trajectory, config: QLearningConfig) -> None:
    """Raise `BehaviourError` unless a learned trajectory walks a shortest path to its task."""
    start, goal = layout.cell_of(trajectory.perspective), layout.objects[trajectory.task]
    walked = trajectory.moves[:-1]
    ok = (
        trajectory.moves[-1] is Move.COLLECT
        and trajectory.end == goal
        and Move.COLLECT not in walked
        and len(walked) == manhattan(start, goal)
    )
    if not ok:
        raise BehaviourError(
            f"Q-learning on layout {layout.name!r} did not converge for "
            f"{trajectory.perspective} -> {trajectory.task}: greedy trajectory "
            f"{' '.join(trajectory.labels)} is not a shortest path of "
            f"{manhattan(start, goal)} moves then collect "
            f"(episodes={config.episodes_for(layout.n_rows * layout.n_cols)}, "
            f"alpha={config.alpha}, epsilon={config.epsilon}, seed={config.seed}); "
            f"use more episodes"
        )


def shortest_paths(layout: Layout, perspective: str, task: str) -> list[tuple[Move, ...]]:
    """Every shortest path from ``perspective`` to object ``task`` and its ``collect``, in
    the order of the moves (`Move`): the open grid's paths are the orders of the
    horizontal and vertical moves between the two cells."""
    start, goal = layout.cell_of(perspective), layout.objects[task]
    dr, dc = goal[0] - start[0], goal[1] - start[1]
    pool = Counter(
        {Move.DOWN if dr > 0 else Move.UP: abs(dr), Move.RIGHT if dc > 0 else Move.LEFT: abs(dc)}
    )
    out: list[tuple[Move, ...]] = []

    def extend(prefix: list[Move]) -> None:
        """Every ordering of the moves left in the pool after ``prefix``."""
        if not +pool:
            out.append((*prefix, Move.COLLECT))
            return
        for move in sorted(+pool):
            pool[move] -= 1
            extend([*prefix, move])
            pool[move] += 1

    extend([])
    return out


def path_distribution(
    behaviours: Behaviours, every_shortest: bool = False
) -> dict[tuple[str, str], list[tuple[tuple[Move, ...], float]]]:
    """What the person walks, per (perspective, task): its one trajectory (probability 1),
    or every shortest path with equal probability (a person who picks one at random)."""
    out = {}
    for t in behaviours:
        if every_shortest:
            paths = shortest_paths(behaviours.layout, t.perspective, t.task)
            out[(t.perspective, t.task)] = [(p, 1.0 / len(paths)) for p in paths]
        else:
            out[(t.perspective, t.task)] = [(t.moves, 1.0)]
    return out


def _check_config(config: QLearningConfig) -> None:
    """Reject parameter values with which Alg. 1 cannot work."""
    problems = []
    if config.episodes is not None and config.episodes < 1:
        problems.append("episodes must be at least 1")
    if not 0 < config.alpha <= 1:
        problems.append("alpha must be in (0, 1]")
    if not 0 <= config.gamma < 1:
        problems.append("gamma must be in [0, 1)")
    if not 0 <= config.epsilon <= 1:
        problems.append("epsilon must be in [0, 1]")
    if config.tie_tolerance < 0:
        problems.append("tie_tolerance must be >= 0")
    if sorted(set(config.preference)) != sorted(config.preference):
        problems.append("preference names a move twice")
    if problems:
        raise BehaviourError("bad Q-learning configuration: " + "; ".join(problems))


def _index(layout: Layout, cell: Cell) -> int:
    """The row-major index of a cell."""
    return cell[0] * layout.n_cols + cell[1]


def walk_cells(layout: Layout, start: Cell, moves: Sequence[Move]) -> tuple[Cell, ...]:
    """Where the person stands before each move, walking `moves` from `start`."""
    cells, cell = [], start
    for move in moves:
        cells.append(cell)
        cell = step(cell, move, layout.n_rows, layout.n_cols)
    return tuple(cells)


__all__ = [
    "BehaviourError",
    "Behaviours",
    "QLearningConfig",
    "Trajectory",
    "learn_behaviours",
    "path_distribution",
    "q_learning",
    "shortest_paths",
    "walk_cells",
]
