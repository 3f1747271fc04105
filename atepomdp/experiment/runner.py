"""Run configurations through the HRC simulation, in processes, one result file each.

Every finished configuration is written atomically to its own CSV under a store
folder named by episodes and seed, so an interrupted run resumes where it stopped and
a half-written file never exists. A stored file is resumed only when it checks
(`check_result`: columns, one row per episode and teammate, counts); one that does not
is simulated again, with a `ResumeWarning`. Results are gathered in the configurations' order,
so the combined frame is the same whatever --jobs is.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from pathlib import Path

import pandas as pd

from atepomdp import _io
from atepomdp._lifetime import worker_pool
from atepomdp.errors import ExperimentError, ResumeWarning
from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.simulation import teams
from atepomdp.simulation.metrics import EPISODE_COLUMNS

# the simulation's per-episode columns the experiment keeps (the tables' numbers)
KEPT_COLUMNS: tuple[str, ...] = tuple(
    c for c in EPISODE_COLUMNS if c not in ("role", "idle", "completed")
)
CONFIG_COLUMNS: tuple[str, ...] = ("layout", "order", "team", "belief", "collision_cost")
RESULT_COLUMNS: tuple[str, ...] = CONFIG_COLUMNS + KEPT_COLUMNS

Simulator = Callable[[Configuration, int, int], pd.DataFrame]
"""simulate(config, episodes, seed) -> one row per episode and teammate."""


def store_folder(root: Path, episodes: int, seed: int, version: str = "") -> Path:
    """Where the per-configuration results of one (episodes, seed, code version) live."""
    tail = f"-{version}" if version else ""
    return Path(root) / f"episodes{episodes}-seed{seed}{tail}"


def result_path(store: Path, config: Configuration) -> Path:
    """The CSV file holding one configuration's episodes."""
    return Path(store) / f"{config.key}.csv"


def tidy(frame: pd.DataFrame, config: Configuration) -> pd.DataFrame:
    """The simulation's frame reduced to RESULT_COLUMNS, labelled with its configuration."""
    missing = [c for c in KEPT_COLUMNS if c not in frame.columns]
    if missing:
        raise ExperimentError(
            f"{config.key}: the simulation's result lacks column(s) {', '.join(missing)}"
        )
    out = frame.loc[:, list(KEPT_COLUMNS)].copy()
    out.insert(0, "collision_cost", config.collision_cost)
    out.insert(0, "belief", config.belief)
    out.insert(0, "team", config.team)
    out.insert(0, "order", config.order)
    out.insert(0, "layout", config.layout)
    out["teammate"] = out["teammate"].astype(str)
    return out.reset_index(drop=True)


def run_one(
    simulate: Simulator, config: Configuration, episodes: int, seed: int, store: Path
) -> Path:
    """Simulate one configuration and write its tidy result atomically; returns the file."""
    frame = tidy(simulate(config, episodes, configuration_seed(seed, config)), config)
    path = result_path(store, config)
    path.parent.mkdir(parents=True, exist_ok=True)
    _io.write_csv(path, frame)
    return path


def read_result(path: Path) -> pd.DataFrame:
    """Read one configuration's result file back with stable dtypes."""
    return pd.read_csv(path, dtype={"belief": str, "teammate": str}, keep_default_na=False)


def teammates_of(team: str) -> int:
    """How many rows an episode of this team has: its people, and its robot if any."""
    member = teams.get(team)
    return len(member.people) + (member.robot is not None)


def check_result(path: Path, config: Configuration, episodes: int) -> str:
    """What is wrong with a stored result file ("" when it is whole): it must read as CSV
    with exactly `RESULT_COLUMNS`, name this configuration on every row, hold each
    episode 0 … episodes − 1 once per teammate, and counts that are whole and >= 0."""
    try:
        frame = read_result(path)
    except (OSError, UnicodeDecodeError, ValueError, pd.errors.ParserError) as exc:
        return f"it does not read as CSV ({exc.__class__.__name__})"
    if tuple(frame.columns) != RESULT_COLUMNS:
        return "its columns are not the experiment's"
    size = teammates_of(config.team)
    if len(frame) != episodes * size:
        return f"it has {len(frame)} rows, not {episodes} episodes x {size} teammates"
    for column in CONFIG_COLUMNS:
        if (frame[column].astype(str) != str(getattr(config, column))).any():
            return f"its {column} column does not name this configuration"
    for column in KEPT_COLUMNS:
        if column == "teammate":
            continue
        values = pd.to_numeric(frame[column], errors="coerce")
        whole = values.notna() & (values >= 0) & (values == values.round())
        if not whole.all():
            return f"its {column} column holds something other than counts"
    counts = frame["episode"].astype(int).value_counts()
    if sorted(counts.index) != list(range(episodes)) or (counts != size).any():
        return "its episodes are not 0 … episodes − 1, each once per teammate"
    return ""


def run_configurations(
    configs: Sequence[Configuration],
    *,
    episodes: int,
    seed: int,
    store: Path,
    jobs: int = 1,
    simulate: Simulator,
    on_done: Callable[[Configuration, bool], None] | None = None,
) -> pd.DataFrame:
    """Run every configuration not yet in the store, then return all results in order.

    `on_done(config, cached)` is called in this process as each configuration is ready.
    """
    store = Path(store)
    todo: list[Configuration] = []
    for config in configs:
        path = result_path(store, config)
        if path.is_file() or path.is_symlink():
            damage = check_result(path, config, episodes)
            if not damage:
                if on_done is not None:
                    on_done(config, True)
                continue
            warnings.warn(
                f"{path} is not a whole result ({damage}): simulating it again",
                ResumeWarning,
                stacklevel=2,
            )
            path.unlink()
        todo.append(config)
    if jobs <= 1 or len(todo) <= 1:
        for config in todo:
            run_one(simulate, config, episodes, seed, store)
            if on_done is not None:
                on_done(config, False)
    else:
        _run_parallel(todo, simulate, episodes, seed, store, jobs, on_done)
    return gather(configs, store)


def _run_parallel(
    todo: Iterable[Configuration],
    simulate: Simulator,
    episodes: int,
    seed: int,
    store: Path,
    jobs: int,
    on_done: Callable[[Configuration, bool], None] | None,
) -> None:
    """Run configurations in `jobs` worker processes; an interruption or a failure stops
    the workers at once (`atepomdp._lifetime.worker_pool`)."""
    with worker_pool(jobs) as pool:
        pending: dict[Future[Path], Configuration] = {
            pool.submit(run_one, simulate, config, episodes, seed, store): config for config in todo
        }
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                config = pending.pop(future)
                future.result()
                if on_done is not None:
                    on_done(config, False)


def gather(configs: Sequence[Configuration], store: Path) -> pd.DataFrame:
    """All configurations' results from the store, concatenated in the given order."""
    frames = [read_result(result_path(store, config)) for config in configs]
    if not frames:
        return pd.DataFrame(columns=list(RESULT_COLUMNS))
    return pd.concat(frames, ignore_index=True)
