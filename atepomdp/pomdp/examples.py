"""Small POMDPs of our own: classic problems written from their published definitions, and a
corridor. The test suite solves them; ``scripts/write_examples.py DIR`` writes them as
``.POMDP`` files (the project keeps them in ``tests/data/problems``).

>>> m = corridor()
>>> m.states
['left-goal', 'cell-1', 'cell-2', 'cell-3', 'right-goal']
>>> float(m.R[m.action_index("left"), m.state_index("cell-1")])
1.0
>>> sorted(EXAMPLES)
['cheese-maze', 'corridor', 'maze-4x3', 'shuttle', 'tiger', 'tiger-95']
>>> m = maze_4x3()
>>> m.n_states, m.n_actions, m.n_observations
(11, 4, 6)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from atepomdp.errors import ModelError
from atepomdp.pomdp.model import TabularPOMDP

#: How an example file says where it comes from (its last header line).
WRITTEN_BY = "Written from atepomdp.pomdp.examples by scripts/write_examples.py."


def tiger(discount: float = 0.75) -> TabularPOMDP:
    """The tiger problem of Kaelbling, Littman & Cassandra (1998), "Planning and acting in
    partially observable stochastic domains", Artificial Intelligence 101.

    A tiger is behind one of two doors. Listening costs 1 and hears the tiger's side right
    85% of the time; opening the tiger's door costs 100, the other door pays 10; opening
    either door starts the problem afresh, the tiger placed anew at random.
    """
    states = ["tiger-left", "tiger-right"]
    actions = ["listen", "open-left", "open-right"]
    observations = ["tiger-left", "tiger-right"]
    T = np.empty((3, 2, 2))
    T[0] = np.eye(2)
    T[1:] = 0.5
    O = np.empty((3, 2, 2))  # noqa: E741
    O[0] = [[0.85, 0.15], [0.15, 0.85]]
    O[1:] = 0.5
    R = np.array([[-1.0, -1.0], [-100.0, 10.0], [10.0, -100.0]])
    return TabularPOMDP(
        states,
        actions,
        observations,
        T,
        O,
        R,
        discount,
        np.full(2, 0.5),
        header=[
            f"The tiger problem (Kaelbling, Littman & Cassandra 1998), discount {discount:g}.",
            WRITTEN_BY,
        ],
    )


def corridor(
    cells: int = 3, left_reward: float = 1.0, right_reward: float = 1.0, discount: float = 0.9
) -> TabularPOMDP:
    """A corridor of ``cells`` unlit cells between two goals; the agent knows only the goals.

    Actions ``left``/``right`` move one cell deterministically. Arriving in a goal pays its
    reward and is seen (``goal``); elsewhere the agent sees ``corridor``. Any action in a
    goal puts the agent back uniformly into the corridor. The start belief is uniform over
    the corridor cells.
    """
    if cells < 1:
        raise ModelError("a corridor needs at least one cell")
    states = ["left-goal", *(f"cell-{i}" for i in range(1, cells + 1)), "right-goal"]
    n = len(states)
    left, right = 0, 1
    T = np.zeros((2, n, n))
    for s in range(1, n - 1):
        T[left, s, s - 1] = 1.0
        T[right, s, s + 1] = 1.0
    for goal in (0, n - 1):
        T[:, goal, 1 : n - 1] = 1.0 / cells
    O = np.zeros((2, n, 2))  # noqa: E741
    O[:, :, 1] = 1.0
    O[:, [0, n - 1], 1] = 0.0
    O[:, [0, n - 1], 0] = 1.0
    R = np.zeros((2, n))
    R[left, 1] = left_reward
    R[right, n - 2] += right_reward
    start = np.zeros(n)
    start[1 : n - 1] = 1.0 / cells
    return TabularPOMDP(
        states,
        ["left", "right"],
        ["goal", "corridor"],
        T,
        O,
        R,
        discount,
        start,
        header=[f"A corridor of {cells} cells between two goals", WRITTEN_BY],
    )


# the four compass moves as (column, row) steps; rows count upwards in the 4x3 maze
_COMPASS = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
_SIDEWAYS = {"north": ("east", "west"), "south": ("west", "east"),
             "east": ("north", "south"), "west": ("south", "north")}  # fmt: skip


def maze_4x3(discount: float = 0.95) -> TabularPOMDP:
    """The 4x3 maze of Russell & Norvig (Artificial Intelligence: A Modern Approach, ch. 17)
    as a POMDP with the sensors of Parr & Russell (1995), "Approximating optimal policies for
    partially observable stochastic domains", IJCAI.

    Columns 1-4, rows 1-3 (row 1 at the bottom), an obstacle in (2, 2), a +1 exit in (4, 3)
    and a -1 exit in (4, 2); every other cell costs 0.04 a step. A move goes the intended
    way with probability 0.8 and to either side at right angles with 0.1 each; a move into
    the edge or the obstacle stays put. The agent senses only whether there is a wall
    directly west and east of it (``west``, ``east``, ``both``, ``neither``) and, in an exit,
    which one (``good``, ``bad``). Any action in an exit collects its reward and starts
    again from a cell chosen uniformly among the nine others, as does the start belief.
    """
    cells = [(c, r) for r in (3, 2, 1) for c in (1, 2, 3, 4) if (c, r) != (2, 2)]
    states = [f"cell-{c}-{r}" for c, r in cells]
    index = {cell: i for i, cell in enumerate(cells)}
    exits = {(4, 3): ("good", 1.0), (4, 2): ("bad", -1.0)}
    inner = [i for i, cell in enumerate(cells) if cell not in exits]
    actions = list(_COMPASS)
    observations = ["west", "east", "both", "neither", "good", "bad"]

    def step(cell: tuple[int, int], move: str) -> int:
        dc, dr = _COMPASS[move]
        target = (cell[0] + dc, cell[1] + dr)
        return index.get(target, index[cell])

    n = len(states)
    T = np.zeros((len(actions), n, n))
    R = np.zeros((len(actions), n))
    O = np.zeros((len(actions), n, len(observations)))  # noqa: E741
    for s, cell in enumerate(cells):
        if cell in exits:
            T[:, s, inner] = 1.0 / len(inner)
            R[:, s] = exits[cell][1]
            O[:, s, observations.index(exits[cell][0])] = 1.0
            continue
        R[:, s] = -0.04
        for a, move in enumerate(actions):
            T[a, s, step(cell, move)] += 0.8
            for side in _SIDEWAYS[move]:
                T[a, s, step(cell, side)] += 0.1
        walls = ((cell[0] - 1, cell[1]) not in index, (cell[0] + 1, cell[1]) not in index)
        seen = {(True, False): "west", (False, True): "east", (True, True): "both"}
        O[:, s, observations.index(seen.get(walls, "neither"))] = 1.0
    start = np.zeros(n)
    start[inner] = 1.0 / len(inner)
    return TabularPOMDP(
        states,
        actions,
        observations,
        T,
        O,
        R,
        discount,
        start,
        header=[
            "The 4x3 maze (Russell & Norvig; the sensors of Parr & Russell 1995): 0.8 ahead,",
            "0.1 each side; walls sensed west and east; exits +1 and -1, -0.04 a step.",
            WRITTEN_BY,
        ],
    )


def cheese_maze(discount: float = 0.95) -> TabularPOMDP:
    """McCallum's cheese maze, from "Overcoming incomplete perception with utile distinction
    memory" (ICML 1993).

    A corridor of five cells with three dead ends hanging from its first, middle and last
    cell, each two cells deep; the cheese lies at the bottom of the middle one. Moves
    (``north``, ``south``, ``east``, ``west``) are deterministic; into a wall the agent
    stays. It perceives only which of the four sides of its cell are walls, so the cells of
    the dead ends look alike; the cheese is seen. Reaching the cheese pays 1, and the next
    action puts the agent in one of the other ten cells at random, as does the start belief.
    """
    # (row, column), row 0 the corridor; the cheese at the foot of the middle dead end
    cells = [(0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 0), (1, 2), (1, 4), (2, 0), (2, 4)]
    cheese = (2, 2)
    cells.append(cheese)
    states = [f"r{r}c{c}" for r, c in cells[:-1]] + ["cheese"]
    index = {cell: i for i, cell in enumerate(cells)}
    steps = {"north": (-1, 0), "south": (1, 0), "east": (0, 1), "west": (0, -1)}
    actions = list(steps)

    def walls(cell: tuple[int, int]) -> str:
        """The sides of a cell that are walls, as n, e, s, w in that order."""
        return "".join(
            side[0]
            for side in ("north", "east", "south", "west")
            if (cell[0] + steps[side][0], cell[1] + steps[side][1]) not in index
        )

    observations: list[str] = []
    for cell in cells[:-1]:
        name = f"walls-{walls(cell)}"
        if name not in observations:
            observations.append(name)
    observations.append("cheese")
    n = len(states)
    goal = index[cheese]
    others = [i for i in range(n) if i != goal]
    T = np.zeros((len(actions), n, n))
    O = np.zeros((len(actions), n, len(observations)))  # noqa: E741
    for s, cell in enumerate(cells):
        if s == goal:
            T[:, s, others] = 1.0 / len(others)
            O[:, s, observations.index("cheese")] = 1.0
            continue
        for a, (dr, dc) in enumerate(steps.values()):
            T[a, s, index.get((cell[0] + dr, cell[1] + dc), s)] = 1.0
        O[:, s, observations.index(f"walls-{walls(cell)}")] = 1.0
    R = T[:, :, goal] * (np.arange(n) != goal)  # arriving at the cheese pays 1
    start = np.zeros(n)
    start[others] = 1.0 / len(others)
    return TabularPOMDP(
        states,
        actions,
        observations,
        T,
        O,
        R,
        discount,
        start,
        header=["The cheese maze (McCallum 1993): walls seen, the cheese pays 1.", WRITTEN_BY],
    )


def shuttle(discount: float = 0.95) -> TabularPOMDP:
    """The shuttle docking problem of Chrisman (1992), "Reinforcement learning with perceptual
    aliasing: the perceptual distinctions approach", AAAI; the noise levels are ours.

    A shuttle ferries supplies between two space stations and should dock at them in turn:
    docking (by backing into a station) at the least recently visited one (``lrv``) pays 10,
    after which it is the most recently visited (``mrv``); going forward into a station it
    faces costs 3. The shuttle sees only ahead of it: whether it is ``docked``, faces a
    station up close (``station-close``) or sees one far off (``station-far``), never which
    station it is, so it must remember where it docked last. Each state is a place and a
    heading: docked at X (facing away), just outside X facing it (``front-X``) or with its
    back to it (``back-X``), or between the stations facing X (``space-X``). Turning around
    always works (docked, it leaves the shuttle just outside, facing the station); going
    forward or backing up while just outside or in space works with probability 0.8 and
    otherwise leaves the shuttle where it was. The start belief is uniform.
    """
    states = ["docked-lrv", "docked-mrv", "front-lrv", "back-lrv", "front-mrv", "back-mrv",
              "space-lrv", "space-mrv"]  # fmt: skip
    actions = ["go-forward", "turn-around", "backup"]
    observations = ["docked", "station-close", "station-far"]
    s = {name: i for i, name in enumerate(states)}
    forward, turn, backup = range(3)
    other = {"lrv": "mrv", "mrv": "lrv"}
    works, fails = 0.8, 0.2  # a move in space or just outside a station
    T = np.zeros((3, 8, 8))
    R = np.zeros((3, 8))

    def move(a: int, here: str, there: str, sure: bool = False) -> None:
        T[a, s[here], s[there]] += 1.0 if sure else works
        T[a, s[here], s[here]] += 0.0 if sure else fails

    for docked in ("docked-lrv", "docked-mrv"):  # once docked, the station is the mrv one
        move(forward, docked, "back-mrv", sure=True)
        move(turn, docked, "front-mrv", sure=True)
        move(backup, docked, "docked-mrv", sure=True)
    for x, y in other.items():
        move(forward, f"back-{x}", f"space-{y}")
        move(turn, f"back-{x}", f"front-{x}", sure=True)
        move(backup, f"back-{x}", f"docked-{x}")
        move(forward, f"front-{x}", f"front-{x}", sure=True)
        move(turn, f"front-{x}", f"back-{x}", sure=True)
        move(backup, f"front-{x}", f"space-{x}")
        move(forward, f"space-{x}", f"front-{x}")
        move(turn, f"space-{x}", f"space-{y}", sure=True)
        move(backup, f"space-{x}", f"back-{y}")
        R[forward, s[f"front-{x}"]] = -3.0
    R[backup, s["back-lrv"]] = 10.0 * works
    seen = {"docked": "docked", "front": "station-close", "back": "station-far",
            "space": "station-far"}  # fmt: skip
    O = np.zeros((3, 8, 3))  # noqa: E741
    for name, i in s.items():
        O[:, i, observations.index(seen[name.split("-")[0]])] = 1.0
    return TabularPOMDP(
        states,
        actions,
        observations,
        T,
        O,
        R,
        discount,
        np.full(8, 1 / 8),
        header=[
            "The shuttle docking problem (Chrisman 1992): dock at the least recently visited",
            "station (+10), do not bump a station (-3); moves work 80% of the time (our choice).",
            WRITTEN_BY,
        ],
    )


#: Every example by its file name (without ``.POMDP``), each with its default parameters.
EXAMPLES: dict[str, Callable[[], TabularPOMDP]] = {
    "tiger": tiger,
    "tiger-95": lambda: tiger(0.95),
    "maze-4x3": maze_4x3,
    "cheese-maze": cheese_maze,
    "shuttle": shuttle,
    "corridor": corridor,
}
