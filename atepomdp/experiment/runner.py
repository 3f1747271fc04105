"""Run configurations through the HRC simulation, in processes, one result file each.

Every finished configuration is written atomically to its own CSV under a store
folder named by episodes and seed, so an interrupted run resumes where it stopped and
a half-written file never exists. A stored file is resumed only when it checks
(`check_result`: columns, one row per episode and teammate, counts); one that does not
is simulated again, with a `ResumeWarning`. Results are gathered in the configurations' order,
so the combined frame is the same whatever --jobs is.

A simulator with `rows` (`RowSimulator`) gives its episodes as rows, written as CSV
without a frame in between; a file in that plain form (no quoting, every field as written)
is checked line by line, and anything else by reading it as a frame, so a file is only
resumed when the frame check would take it too.
"""

from __future__ import annotations

import csv
import io
import re
import warnings
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import pandas as pd

from atepomdp import _io, layouts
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

HEADER = ",".join(RESULT_COLUMNS)  # a result file's first line


@runtime_checkable
class RowSimulator(Protocol):
    """A simulator that also gives its episodes as rows (one dict per episode and
    teammate, with at least `KEPT_COLUMNS`), so no frame need be built."""

    def __call__(self, config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
        """One row per episode and teammate."""

    def rows(self, config: Configuration, episodes: int, seed: int) -> list[dict[str, Any]]:
        """The same episodes as rows."""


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


def tidy_text(rows: Sequence[dict[str, Any]], config: Configuration) -> str:
    """The CSV text of `tidy` of these rows' frame, written from the rows directly (the
    same writer, so the same bytes)."""
    missing = [c for c in KEPT_COLUMNS if any(c not in row for row in rows) or not rows]
    if missing:
        raise ExperimentError(
            f"{config.key}: the simulation's result lacks column(s) {', '.join(missing)}"
        )
    head = [getattr(config, column) for column in CONFIG_COLUMNS]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(RESULT_COLUMNS)
    for row in rows:
        kept = [str(row[c]) if c == "teammate" else row[c] for c in KEPT_COLUMNS]
        writer.writerow([*head, *kept])
    return buffer.getvalue()


def result_text(simulate: Simulator, config: Configuration, episodes: int, seed: int) -> str:
    """The CSV text of one configuration's result file (from rows when the simulator
    gives them, else from its frame)."""
    seed = configuration_seed(seed, config)
    if isinstance(simulate, RowSimulator):
        return tidy_text(simulate.rows(config, episodes, seed), config)
    return _io.csv_text(tidy(simulate(config, episodes, seed), config))


def run_one(
    simulate: Simulator, config: Configuration, episodes: int, seed: int, store: Path
) -> Path:
    """Simulate one configuration and write its tidy result atomically; returns the file."""
    text = result_text(simulate, config, episodes, seed)
    path = result_path(store, config)
    path.parent.mkdir(parents=True, exist_ok=True)
    # checked whenever a later run resumes from it (`check_result`, every episode once per
    # teammate): a lost or cut file is found and simulated again, so no disk syncs
    _io.write_text(path, text, durable=False)
    return path


def read_result(path: Path) -> pd.DataFrame:
    """Read one configuration's result file back with stable dtypes."""
    return _read_csv(path)


def _read_csv(source: Path | io.StringIO) -> pd.DataFrame:
    """Result rows from a file or a text, with the dtypes every reader uses."""
    return pd.read_csv(source, dtype={"belief": str, "teammate": str}, keep_default_na=False)


def teammates_of(team: str) -> int:
    """How many rows an episode of this team has: its people, and its robot if any."""
    member = teams.get(team)
    return len(member.people) + (member.robot is not None)


def check_result(path: Path, config: Configuration, episodes: int) -> str:
    """What is wrong with a stored result file ("" when it is whole): it must read as CSV
    with exactly `RESULT_COLUMNS`, name this configuration on every row, hold each
    episode 0 … episodes − 1 once per teammate, and counts that are whole and >= 0.

    A file in the plain form the runner writes is checked line by line
    (`plainly_whole`); any other is read as a frame and checked column by column.
    """
    try:
        if plainly_whole(Path(path).read_text(encoding="utf-8"), config, episodes):
            return ""
    except (OSError, UnicodeDecodeError):
        pass  # the frame check names what is wrong
    return _frame_problems(path, config, episodes)


_COUNT = re.compile(r"[0-9]{1,18}")  # a whole count >= 0 as the CSV writer writes it
# a plain line after the configuration's values: the episode (group 1), the teammate (no
# comma, quote or carriage return), then every other kept column's count
assert KEPT_COLUMNS[:2] == ("episode", "teammate"), "the plain line's order"
_PLAIN_TAIL = re.compile(
    rf"({_COUNT.pattern}),[^,\"\r]*" + rf"(?:,{_COUNT.pattern})" * (len(KEPT_COLUMNS) - 2)
)
_WORD = re.compile(r"[A-Za-z0-9_-]+")  # a name, read back as text unless it is a number


def _plain_name(value: object) -> bool:
    """Whether a configuration's value reads back from CSV as the same text: a word that
    is not a number, boolean or NaN in any reader's eyes, or (a belief) empty."""
    text = str(value)
    if text == "":
        return True
    if not _WORD.fullmatch(text) or text.lower() in ("true", "false"):
        return False
    try:
        float(text)
    except ValueError:
        return True
    return False


def plainly_whole(text: str, config: Configuration, episodes: int) -> bool:
    """Whether ``text`` is a whole result of ``config`` in the runner's plain form: the
    header, then one line per episode and teammate, each this configuration's values as
    written, the episode and counts as digits, no quoting, and each episode 0 …
    episodes − 1 once per teammate. True only where `check_result`'s frame check holds
    too; False says nothing (that check decides)."""
    names = [config.layout, config.order, config.team, config.belief]
    if not all(_plain_name(v) for v in names) or not _COUNT.fullmatch(str(config.collision_cost)):
        return False
    lines = text.split("\n")
    size = teammates_of(config.team)
    if lines[0] != HEADER or lines[-1] != "" or len(lines) != episodes * size + 2:
        return False
    prefix = ",".join([*names, str(config.collision_cost)]) + ","
    start = len(prefix)
    seen: dict[int, int] = {}
    for line in lines[1:-1]:
        match = _PLAIN_TAIL.fullmatch(line, start) if line.startswith(prefix) else None
        if match is None:
            return False
        episode = int(match[1])
        seen[episode] = seen.get(episode, 0) + 1
    return sorted(seen) == list(range(episodes)) and all(n == size for n in seen.values())


def _frame_problems(path: Path, config: Configuration, episodes: int) -> str:
    """`check_result` of a file read as a frame."""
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
    run_missing(
        configs,
        episodes=episodes,
        seed=seed,
        store=store,
        jobs=jobs,
        simulate=simulate,
        on_done=on_done,
    )
    return gather(configs, store)


def run_missing(
    configs: Sequence[Configuration],
    *,
    episodes: int,
    seed: int,
    store: Path,
    jobs: int = 1,
    simulate: Simulator,
    on_done: Callable[[Configuration, bool], None] | None = None,
) -> None:
    """`run_configurations` without gathering: run every configuration not yet in the
    store (those of one policy bank in one worker task, `tasks`)."""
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


def task_key(config: Configuration) -> tuple[str, ...]:
    """Which configurations one worker task runs together: those of a layout whose robot
    thinks with the same policy bank (the worker loads each policy once), and otherwise
    every cost of one configuration (its collision-free episodes are simulated once)."""
    team = teams.get(config.team)
    if team.ate:
        return (config.layout, team.bank_name())
    return (config.layout, config.order, config.team, config.belief)


def tasks(configs: Iterable[Configuration]) -> list[list[Configuration]]:
    """The configurations grouped by `task_key`, each group in the given order; the
    groups heaviest first (those of a policy bank, the largest layouts' first, then the
    rest as they first appear), so no worker is left with a long task at the end."""
    groups: dict[tuple[str, ...], list[Configuration]] = {}
    for config in configs:
        groups.setdefault(task_key(config), []).append(config)
    return sorted(groups.values(), key=_lightness)


def _lightness(group: list[Configuration]) -> tuple[int, int]:
    """Sorts heavy tasks first: a bank's before the others, larger layouts first."""
    layout = layouts.load(group[0].layout)
    return (0 if teams.get(group[0].team).ate else 1, -layout.n_rows * layout.n_cols)


def run_task(
    simulate: Simulator, configs: Sequence[Configuration], episodes: int, seed: int, store: Path
) -> list[Path]:
    """`run_one` for each configuration of a task, in order (a worker's task)."""
    return [run_one(simulate, config, episodes, seed, store) for config in configs]


def _run_parallel(
    todo: Iterable[Configuration],
    simulate: Simulator,
    episodes: int,
    seed: int,
    store: Path,
    jobs: int,
    on_done: Callable[[Configuration, bool], None] | None,
) -> None:
    """Run configurations in `jobs` worker processes, a task (`tasks`) at a time; an
    interruption or a failure stops the workers at once (`atepomdp._lifetime.worker_pool`)."""
    with worker_pool(jobs) as pool:
        pending: dict[Future[list[Path]], list[Configuration]] = {
            pool.submit(run_task, simulate, group, episodes, seed, store): group
            for group in tasks(todo)
        }
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                group = pending.pop(future)
                future.result()
                if on_done is not None:
                    for config in group:
                        on_done(config, False)


def gather(configs: Sequence[Configuration], store: Path) -> pd.DataFrame:
    """All configurations' results from the store, concatenated in the given order: read
    as one text when every file starts with the header (one parse, not one per file),
    else file by file."""
    if not configs:
        return pd.DataFrame(columns=list(RESULT_COLUMNS))
    paths = [result_path(store, config) for config in configs]
    texts = [path.read_text(encoding="utf-8") for path in paths]
    first = HEADER + "\n"
    if not all(text.startswith(first) for text in texts):
        return pd.concat([read_result(path) for path in paths], ignore_index=True)
    bodies = [text[len(first) :] for text in texts]
    whole = first + "".join(b if b.endswith("\n") or not b else b + "\n" for b in bodies)
    return _read_csv(io.StringIO(whole))
