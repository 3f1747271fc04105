"""`atepomdp studies --out DIR`: the studies at scale, resumable, then their report.

Chapter 4's teams on ``--random-layouts N`` random layouts (on Dask: a LocalCluster by
default, ``--scheduler tcp://HOST:PORT`` for a cluster; ``--jobs N`` for processes on
one machine), and the scaling study of the models' sizes and solve costs (one
measurement at a time, in this process), the ATE robot against realistic people
(single-trajectory and robust models) and the teams of several people. Results stream
to DIR/KIND/parts/*.parquet as tasks finish; running the command again does only what is
missing. When a study is complete its rows are in DIR/KIND.parquet, and DIR/report.md
shows every study.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import click

from atepomdp.ate.planning import STRATEGIES


class _Progress:
    """A progress bar on a terminal; elsewhere a line at every tenth of the tasks."""

    def __init__(self, label: str, total: int, enabled: bool) -> None:
        """Start counting ``total`` tasks under ``label``."""
        self.label = label
        self.total = total
        self.enabled = enabled
        self.counts = {"ran": 0, "resumed": 0, "skipped": 0}
        self.began = time.perf_counter()
        self.bar: Any = None
        self.next_line = 0
        if enabled and total and sys.stderr.isatty():
            self.bar = click.progressbar(
                length=total, label=f"{label:<14}", file=sys.stderr, show_pos=True, show_eta=True
            )
            self.bar.__enter__()

    def __call__(self, task: Any, how: str) -> None:
        """One task is ready."""
        self.counts[how] += 1
        if self.bar is not None:
            self.bar.update(1)
            return
        done = sum(self.counts.values())
        if how == "resumed" and done < self.total:
            return  # resumed tasks come first, all at once: one line when work starts
        if self.enabled and (done >= self.next_line or done == self.total):
            self.next_line = done + max(1, self.total // 10)
            click.echo(f"{self.label}: {done}/{self.total} tasks ({self.describe()})", err=True)

    def describe(self) -> str:
        """`12 ran, 30 resumed, 0.8 tasks/s`."""
        ran = self.counts["ran"]
        rate = ran / max(time.perf_counter() - self.began, 1e-9)
        parts = [f"{ran} ran", f"{self.counts['resumed']} resumed"]
        if self.counts["skipped"]:
            parts.append(f"{self.counts['skipped']} not tried")
        return ", ".join(parts) + f", {rate:.2f} tasks/s"

    def close(self) -> None:
        """Finish the bar."""
        if self.bar is not None:
            self.bar.__exit__(None, None, None)
            self.bar = None


@click.command("studies")
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    required=True,
    help="Results folder (created; an earlier run there is resumed).",
)
@click.option(
    "--random-layouts",
    "n_layouts",
    type=click.IntRange(min=0),
    default=1000,
    show_default=True,
    help="Random layouts for chapter 4's teams (0: not run).",
)
@click.option(
    "--episodes",
    type=click.IntRange(min=1),
    default=10,
    show_default=True,
    help="Episodes per team, order and random layout.",
)
@click.option(
    "--method",
    type=click.Choice(STRATEGIES),
    default="grid",
    show_default=True,
    help="How the robots' ATE models are solved on the random layouts.",
)
@click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="The studies' seed: every layout and episode seed comes from it.",
)
@click.option(
    "--scheduler",
    default=None,
    metavar="local[:W] | tcp://HOST:PORT",
    help="Dask: a LocalCluster of W workers (default local:2), or a running scheduler.",
)
@click.option(
    "--jobs",
    type=click.IntRange(min=1),
    default=None,
    help="Worker processes on this machine instead of Dask (1: in this process).",
)
@click.option(
    "--scaling/--no-scaling",
    default=True,
    show_default=True,
    help="Also measure the models' sizes and solve costs on growing random layouts.",
)
@click.option(
    "--scaling-replicates",
    type=click.IntRange(min=1),
    default=3,
    show_default=True,
    help="Random layouts per size of the scaling study.",
)
@click.option(
    "--scaling-limit",
    type=click.FloatRange(min=1),
    default=30.0,
    show_default=True,
    help="Seconds after which a scaling measurement is stopped (it fits within 10 s).",
)
@click.option(
    "--robustness/--no-robustness",
    default=True,
    show_default=True,
    help="Also run the ATE robot against pauses, detours and a noisy sensor (Sample).",
)
@click.option(
    "--people-study/--no-people-study",
    default=True,
    show_default=True,
    help="Also run the teams of one and two people (Sample, 7x7).",
)
@click.pass_context
def command(
    ctx: click.Context,
    out: Path,
    n_layouts: int,
    episodes: int,
    method: str,
    seed: int,
    scheduler: str | None,
    jobs: int | None,
    scaling: bool,
    scaling_replicates: int,
    scaling_limit: float,
    robustness: bool,
    people_study: bool,
) -> None:
    """Run the studies at scale into OUT (resumable) and write OUT/report.md."""
    from atepomdp.errors import ExperimentError
    from atepomdp.experiment.studies import (
        Engine,
        GeneralisationStudy,
        PeopleStudy,
        RobustnessStudy,
        StudyStore,
        run_study,
    )
    from atepomdp.experiment.studies.scaling import ScalingStudy
    from atepomdp.experiment.studies.store import pyarrow
    from atepomdp.report.studies import write_studies_report

    verbosity = (ctx.obj or {}).get("verbosity", 0)
    try:
        engine = Engine.parse(scheduler, jobs)
    except ExperimentError as exc:  # a usage error, shown as one
        raise click.UsageError(str(exc)) from None
    pyarrow()  # a clear message before any work when the extra is missing
    studies: list[Any] = []
    if n_layouts:
        studies.append(
            GeneralisationStudy(layouts=n_layouts, episodes=episodes, seed=seed, method=method)
        )
    if scaling:
        studies.append(
            ScalingStudy(replicates=scaling_replicates, seed=seed, hard_limit=scaling_limit)
        )
    if robustness:
        studies.append(RobustnessStudy(episodes=episodes, seed=seed))
    if people_study:
        studies.append(PeopleStudy(episodes=episodes, seed=seed))
    for study in studies:
        tasks = len(study.tasks())
        where = "this process, one at a time" if study.timed else engine.describe()
        if verbosity >= 0:
            click.echo(f"{study.name}: {tasks} tasks on {where}", err=True)
        progress = _Progress(study.name, tasks, enabled=verbosity >= 0)
        try:
            done = run_study(study, StudyStore(out, study), engine, on_done=progress)
        finally:
            progress.close()
        click.echo(
            f"{study.name}: {done.ran} tasks ran, {done.resumed} resumed"
            + (f", {done.skipped} not tried" if done.skipped else "")
            + f" in {done.seconds:.1f} s -> {StudyStore(out, study).result_path}"
        )
    report = write_studies_report(out)
    click.echo(f"wrote {report}")
