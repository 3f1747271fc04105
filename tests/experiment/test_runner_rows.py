"""The runner's quick paths must change nothing: result files written from rows are the
bytes of the frame path, a stored file is taken line by line only where the frame check
takes it too, gathering in one parse gives the frame of per-file reads, and tasks group
the configurations that share what a worker keeps (policy banks, collision-free
episodes)."""

from __future__ import annotations

import random
from pathlib import Path

import pandas as pd
import pytest

from atepomdp.experiment.grid import Configuration, experiment_grid
from atepomdp.experiment.runner import (
    HEADER,
    RowSimulator,
    _frame_problems,
    check_result,
    gather,
    plainly_whole,
    read_result,
    result_path,
    run_configurations,
    task_key,
    tasks,
)
from atepomdp.experiment.simulate import Simulation, _run
from atepomdp.experiment.sweep import sweep_grid

EPISODES = 4
PLAIN = [
    c for c in experiment_grid(["sample"]) if c.team in ("none", "human", "random", "distance")
]


class FrameOnly:
    """The same simulation without `rows`: the runner takes the frame path."""

    def __init__(self) -> None:
        self.simulation = Simulation()

    def __call__(self, config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
        return self.simulation(config, episodes, seed)


@pytest.fixture(scope="module")
def stores(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Sample's teams without a model at two costs, stored once from rows, once from frames."""
    configs = PLAIN + sweep_grid(PLAIN, [0, 3])
    rows = tmp_path_factory.mktemp("rows")
    frames = tmp_path_factory.mktemp("frames")
    assert isinstance(Simulation(), RowSimulator) and not isinstance(FrameOnly(), RowSimulator)
    run_configurations(configs, episodes=EPISODES, seed=2, store=rows, simulate=Simulation())
    run_configurations(configs, episodes=EPISODES, seed=2, store=frames, simulate=FrameOnly())
    return rows, frames


def test_files_from_rows_are_the_bytes_of_the_frame_path(stores: tuple[Path, Path]) -> None:
    rows, frames = stores
    for config in PLAIN + sweep_grid(PLAIN, [0, 3]):
        assert result_path(rows, config).read_bytes() == result_path(frames, config).read_bytes()


def test_one_parse_gathers_the_frame_of_per_file_reads(stores: tuple[Path, Path]) -> None:
    rows, _ = stores
    configs = PLAIN + sweep_grid(PLAIN, [0, 3])
    apart = pd.concat([read_result(result_path(rows, c)) for c in configs], ignore_index=True)
    pd.testing.assert_frame_equal(gather(configs, rows), apart)
    # a file that does not start with the header is read on its own, the same frame
    path = result_path(rows, configs[0])
    text = path.read_text()
    path.write_text("\ufeff" + text)
    try:
        gathered = gather(configs, rows)
    finally:
        path.write_text(text)
    assert gathered.shape == apart.shape


def _mutations(text: str, rng: random.Random) -> list[str]:
    """Ways a stored file can differ from what was written: a character changed,
    inserted or removed anywhere, a line dropped, doubled or swapped, a field quoted."""
    lines = text.split("\n")
    out = []
    for _ in range(60):
        i = rng.randrange(len(text))
        out.append(text[:i] + rng.choice('0123456789,"x-\r\n. ') + text[i + 1 :])
        out.append(text[:i] + rng.choice("0123456789,x") + text[i:])
        out.append(text[:i] + text[i + 1 :])
    for j in range(1, len(lines) - 1):
        out.append("\n".join(lines[:j] + lines[j + 1 :]))
        out.append("\n".join(lines[: j + 1] + lines[j:]))
        fields = lines[j].split(",")
        k = rng.randrange(len(fields))
        quoted = ",".join(f'"{f}"' if n == k else f for n, f in enumerate(fields))
        out.append("\n".join([*lines[:j], quoted, *lines[j + 1 :]]))
    return out


def test_the_line_check_takes_only_what_the_frame_check_takes(
    stores: tuple[Path, Path], tmp_path: Path
) -> None:
    """Hundreds of damaged copies: whatever `plainly_whole` takes, the frame check takes
    too, and `check_result` says what the frame check says."""
    rows, _ = stores
    rng = random.Random(11)
    taken = refused = 0
    for config in (PLAIN[2], PLAIN[-1]):
        text = result_path(rows, config).read_text()
        assert plainly_whole(text, config, EPISODES)
        for mutated in _mutations(text, rng):
            path = tmp_path / "r.csv"
            path.write_text(mutated)
            frame = _frame_problems(path, config, EPISODES)
            if plainly_whole(mutated, config, EPISODES):
                taken += 1
                assert frame == "", mutated
            else:
                refused += 1
            assert check_result(path, config, EPISODES) == frame
    assert taken and refused


def test_names_a_reader_could_take_for_numbers_go_to_the_frame_check(tmp_path: Path) -> None:
    """A layout called `1e3` reads back as the number 1000.0, which is not its name: the
    line check does not take such a file, and the frame check refuses it."""
    config = Configuration("1e3", "random", "none")
    text = HEADER + "\n1e3,random,none,,1,0,human,4,4,9,0,13,0,0,0\n"
    path = tmp_path / "r.csv"
    path.write_text(text)
    assert not plainly_whole(text, config, 1)
    assert "layout column" in check_result(path, config, 1)
    plain = Configuration("5x5a", "random", "none")
    assert plainly_whole(text.replace("1e3", "5x5a"), plain, 1)


def test_tasks_group_a_banks_configurations_and_a_configurations_costs() -> None:
    base = experiment_grid(["sample", "6x6"])
    configs = base + sweep_grid(base, range(4))
    groups = tasks(configs)
    assert sorted(c for g in groups for c in g) == sorted(configs)
    assert len({task_key(g[0]) for g in groups}) == len(groups)
    for group in groups:
        assert len({task_key(c) for c in group}) == 1
        assert group == [c for c in configs if task_key(c) == task_key(group[0])]
    banked = [len(task_key(g[0])) == 2 for g in groups]  # heaviest first: banks, 6x6's
    assert banked == sorted(banked, reverse=True)
    assert [g[0].layout for g in groups[:4]] == ["6x6"] * 4
    by_key = {task_key(g[0]): g for g in groups}
    d_full = by_key[("6x6", "D-full")]
    assert {(c.order, c.belief, c.collision_cost) for c in d_full} == {
        (o, b, c) for o in ("random", "arranged") for b in ("partial", "full") for c in range(4)
    }
    distance = by_key[("sample", "arranged", "distance", "")]
    assert [c.collision_cost for c in distance] == [1, 0, 2, 3]


def test_collision_free_episodes_are_kept_per_configuration_less_its_cost() -> None:
    simulation = Simulation()
    config = Configuration("sample", "random", "ate-d", "partial", 1)
    run = simulation.collision_free
    same = run("sample", _run(config, 5, 7))
    assert run("sample", _run(config.at_cost(4), 5, 7)) is same
    others = [
        run("sample", _run(config, 6, 7)),
        run("sample", _run(config, 5, 8)),
        run("5x5a", _run(config, 5, 7)),
        run("sample", _run(Configuration("sample", "random", "ate-d", "full"), 5, 7)),
        run("sample", _run(Configuration("sample", "arranged", "ate-d", "partial"), 5, 7)),
        run("sample", _run(Configuration("sample", "random", "ate-d-full", "partial"), 5, 7)),
    ]
    assert all(o is not same for o in others)
    assert len({id(o) for o in others}) == len(others)
