"""Play recordings: one JSON line per finished episode, and their replay.

A recording is a JSON Lines file. Each line is one episode's record (`PlaySession`): the
format (``atepomdp-play/1``), the layout's name and file text, the Q-learning seed of the
behaviours, the simulation's configuration (team, belief, order, seed, episode, collision
cost, threshold, method, timing, location observations), the start and the drawn order,
every step (the person's action, every teammate's turn, the robot's belief over tasks,
its indication, the events, the trace line, the seconds the person took) and the
episode's result rows. A line is added whole (`append_line`: the file is replaced in one
rename), so a server killed at any moment leaves every finished episode and no half line.

`replay` runs the recorded episode again through the simulation, the participant's
recorded actions given step by step, and compares every step's trace line and the result
rows with the recording.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from atepomdp import _io
from atepomdp.behaviours import QLearningConfig, learn_behaviours
from atepomdp.errors import OutputError, RecordError
from atepomdp.layouts import Layout
from atepomdp.layouts.parser import parse
from atepomdp.play.session import FORCED, RECORD_FORMAT, make_team
from atepomdp.simulation.loop import Episode, SimulationConfig, StepResult, episode_setup
from atepomdp.simulation.teams import Banks

#: the fields every record holds
RECORD_FIELDS = (
    "format",
    "layout",
    "layout_text",
    "q_learning_seed",
    "team",
    "belief",
    "order",
    "seed",
    "episode",
    "collision_cost",
    "threshold",
    "method",
    "timing",
    "location_observations",
    "start",
    "order_of_tasks",
    "steps",
    "metrics",
)


def record_line(record: dict[str, Any]) -> str:
    """A record as its one line of JSON."""
    return json.dumps(record, ensure_ascii=False, separators=(",", ":"))


def append_record(path: str | os.PathLike[str], record: dict[str, Any]) -> None:
    """Add one finished episode to the recording at ``path``, whole or not at all."""
    _io.append_line(path, record_line(record))


def check_record_file(path: str | os.PathLike[str]) -> Path:
    """That episodes can be added to ``path``: its folder exists and takes a new file, and
    the file, if there is one, is a recording already (never someone else's file).
    An `OutputError` or a `RecordError` otherwise."""
    target = Path(path)
    if target.is_dir():
        raise OutputError(target, "it is a folder, not a recording file")
    folder = target.parent
    if not folder.is_dir():
        raise OutputError(target, f"its folder {folder} does not exist")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.")
    except OSError as exc:
        raise OutputError(target, exc.strerror or str(exc), exc.errno) from None
    os.close(fd)
    os.unlink(probe)
    if target.exists():
        read_records(target)
    return target


def read_records(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """Every episode record of a recording, in file order; `RecordError` at the first line
    that is not one (its file and line)."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RecordError("no such recording", source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordError(f"cannot read the recording: {exc}", source) from None
    if text and not text.endswith("\n"):
        raise RecordError("the last line is not whole", source, text.count("\n") + 1)
    records = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            raise RecordError(f"not JSON: {exc.msg}", source, number, exc.colno) from None
        if not isinstance(record, dict) or record.get("format") != RECORD_FORMAT:
            raise RecordError(f"not a play record (format {RECORD_FORMAT})", source, number)
        missing = [field for field in RECORD_FIELDS if field not in record]
        if missing:
            raise RecordError(f"the record lacks {', '.join(missing)}", source, number)
        record["_source"] = (source, number)
        records.append(record)
    return records


def record_layout(record: dict[str, Any]) -> Layout:
    """The layout a record was played on, from the text it holds."""
    return parse(str(record["layout_text"]), source=f"<{record['layout']}>")


def record_config(record: dict[str, Any]) -> SimulationConfig:
    """The simulation configuration a record was played with."""
    return SimulationConfig(
        team=str(record["team"]),
        belief=record["belief"],
        order=str(record["order"]),
        episodes=int(record["episode"]) + 1,
        seed=int(record["seed"]),
        collision_cost=int(record["collision_cost"]),
        threshold=int(record["threshold"]),
        method=str(record["method"]),
        location_observations=bool(record["location_observations"]),
        timing=str(record["timing"]),
    )


@dataclass(frozen=True)
class Replay:
    """A recorded episode run again: its steps, result rows, and where it differs."""

    record: dict[str, Any]
    steps: list[StepResult]
    rows: list[dict[str, Any]]
    differences: list[str]

    @property
    def same(self) -> bool:
        """Whether every step and the result rows are as recorded."""
        return not self.differences

    @property
    def where(self) -> str:
        """FILE:LINE of the record, for messages."""
        source, line = self.record.get("_source", ("<record>", 0))
        return f"{source}:{line}"


def replay(record: dict[str, Any], policies: Banks | None = None) -> Replay:
    """Run a recorded episode again with the participant's recorded actions.

    Args:
        record: one record (`read_records`).
        policies: the banks the ATE robot thinks with (default: solved on demand).

    Returns:
        The re-simulated steps and rows, and each difference from the recording (a step's
        trace line, the rows); a `RecordError` when a recorded action is not one the
        person could take at its step.
    """
    source, line = record.get("_source", ("<record>", None))
    layout = record_layout(record)
    behaviours = learn_behaviours(layout, QLearningConfig(seed=int(record["q_learning_seed"])))
    config = record_config(record)
    config = SimulationConfig(**{**config.__dict__, "belief": config.robot_belief})
    config.check()
    world, start, rng = episode_setup(layout, behaviours, config, int(record["episode"]))
    team = make_team(config, behaviours, policies)
    participant = team[0]
    episode = Episode(world, team, start, rng, config.collision_cost)
    differences = []
    if start != record["start"] or list(world.order) != list(record["order_of_tasks"]):
        differences.append(
            f"the seed gives start {start} and order {','.join(world.order)}, the record "
            f"{record['start']} and {','.join(record['order_of_tasks'])}"
        )
    steps = []
    for recorded in record["steps"]:
        if episode.done:
            differences.append(f"the episode ended in step {episode.t}, the record goes on")
            break
        action = recorded["action"]
        turn = episode.person_turn(participant)
        options = [turn] if turn in FORCED else episode.options(participant)
        if action not in options:
            raise RecordError(
                f"step {episode.t + 1}: the person cannot {action!r} (it may: "
                f"{', '.join(options) or 'nothing'})",
                source,
                line,
            )
        participant.action = None if turn in FORCED else action  # type: ignore[attr-defined]
        result = episode.step()
        steps.append(result)
        if result.line != recorded["trace"]:
            differences.append(
                f"step {result.t}: recorded {recorded['trace'].strip()!r}, "
                f"replayed {result.line.strip()!r}"
            )
    if not episode.done:
        differences.append(f"the recorded steps end at step {episode.t} before the episode")
        return Replay(record, steps, [], differences)
    rows = episode.rows()
    if rows != record["metrics"]:
        differences.append(f"the results differ: recorded {record['metrics']}, replayed {rows}")
    return Replay(record, steps, rows, differences)


def describe_record(record: dict[str, Any]) -> str:
    """A record's one-line heading: layout, team, order, seed, episode, start."""
    belief = f" b_{record['belief']}" if record["belief"] else ""
    return (
        f"{record['layout']}: {record['team']}{belief}, {record['order']} order, seed "
        f"{record['seed']}, episode {record['episode']}, start {record['start']}, "
        f"tasks {','.join(record['order_of_tasks'])}"
    )
