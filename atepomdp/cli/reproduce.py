"""`atepomdp reproduce`: every experiment of chapter 4, then tables, figures and report.md.

Runs are resumable: each finished configuration is stored under OUT/runs, so running
the command again (or after an interruption) only does what is missing, and the
solver cache makes the models free the second time.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from atepomdp.experiment.grid import LAYOUTS, Configuration


def _costs(ctx: click.Context, param: click.Parameter, value: str) -> tuple[int, ...]:
    """Parse `0..10` or `0,1,5`: whole, non-negative collision costs."""
    try:
        if ".." in value:
            low, high = (int(p) for p in value.split("..", 1))
            costs = tuple(range(low, high + 1))
        else:
            costs = tuple(int(p) for p in value.split(",") if p.strip())
    except ValueError:
        raise click.BadParameter(f"{value!r}: expected A..B or a comma list of integers") from None
    if not costs or min(costs) < 0:
        raise click.BadParameter(f"{value!r}: costs must be non-negative and at least one")
    return tuple(sorted(set(costs)))


def _layouts(ctx: click.Context, param: click.Parameter, value: tuple[str, ...]) -> tuple[str, ...]:
    """Accept layout names (comma- or space-separated, repeated); default: all six."""
    names = [n.strip().lower() for v in value for n in v.replace(",", " ").split() if n.strip()]
    unknown = [n for n in names if n not in LAYOUTS]
    if unknown:
        raise click.BadParameter(
            f"unknown layout(s) {', '.join(unknown)}; choose from {', '.join(LAYOUTS)}"
        )
    return tuple(dict.fromkeys(names)) if names else LAYOUTS


class _Bars:
    """A click progress bar per stage on stderr, only when stderr is a terminal."""

    def __init__(self, enabled: bool) -> None:
        """Bars only when `enabled` (stderr is a terminal and not --quiet)."""
        self.enabled = enabled
        self.bar: Any = None  # click's ProgressBar while a stage runs
        self.counts: dict[str, list[int]] = {}  # stage -> [simulated, resumed]

    def __call__(self, stage: str, total: int) -> Callable[[Configuration, bool], None]:
        """Start a stage's bar; returns the callback counting its configurations."""
        self.close()
        if self.enabled and total:
            self.bar = click.progressbar(
                length=total,
                label=f"{stage:<12}",
                file=sys.stderr,
                show_pos=True,
                item_show_func=lambda key: key or "",
            )
            self.bar.__enter__()

        counts = self.counts.setdefault(stage, [0, 0])

        def done(config: Configuration, cached: bool) -> None:
            """Count one finished configuration and advance the bar."""
            counts[1 if cached else 0] += 1
            if self.bar is not None:
                self.bar.update(1, config.key)

        return done

    def close(self) -> None:
        """Finish the current bar, if any."""
        if self.bar is not None:
            self.bar.__exit__(None, None, None)
            self.bar = None


@click.command("reproduce")
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("results"),
    show_default=True,
    help="Results folder (created).",
)
@click.option(
    "--episodes",
    type=click.IntRange(min=1),
    default=20,
    show_default=True,
    help="Episodes per configuration.",
)
@click.option(
    "--layouts",
    "layouts",
    multiple=True,
    callback=_layouts,
    help="Layouts to run (default: all six), e.g. --layouts sample,5x5a.",
)
@click.option(
    "--jobs",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Worker processes for the solves and the simulations.",
)
@click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Global seed; each configuration's seed is derived from it.",
)
@click.option(
    "--collision-costs",
    "costs",
    default="0..10",
    show_default=True,
    callback=_costs,
    help="Costs c of the sweep: A..B or a comma list.",
)
@click.option(
    "--solve-budget",
    "budget",
    type=click.FloatRange(min=0.1),
    default=10.0,
    show_default=True,
    help="Seconds of exact incprune per model before the grid method is used.",
)
@click.option(
    "--fidelity-episodes",
    type=click.IntRange(min=1),
    default=20,
    show_default=True,
    help="Episodes of the comparison with the dissertation's tables (and the timing "
    "study); other than --episodes, the configurations are run again with as many, so a "
    "departure can be told from sampling noise. The tables keep --episodes.",
)
@click.option(
    "--location-study/--no-location-study",
    "location",
    default=True,
    show_default=True,
    help="Also run the location-observation study on the layouts and Two-Starts.",
)
@click.pass_context
def command(
    ctx: click.Context,
    out: Path,
    episodes: int,
    layouts: tuple[str, ...],
    jobs: int,
    seed: int,
    costs: tuple[int, ...],
    budget: float,
    fidelity_episodes: int,
    location: bool,
) -> None:
    """Run chapter 4's experiments and write tables, figures and report.md into OUT."""
    from atepomdp.experiment.reproduction import Plan, run_reproduction
    from atepomdp.report.build import write_report
    from atepomdp.report.fidelity import fidelity_shares

    verbosity = (ctx.obj or {}).get("verbosity", 0)
    started = time.perf_counter()
    bars = _Bars(enabled=sys.stderr.isatty() and verbosity >= 0)
    plan = Plan(
        out=out,
        layouts=layouts,
        episodes=episodes,
        seed=seed,
        jobs=jobs,
        costs=costs,
        budget=budget,
        location_study=location,
        fidelity_episodes=fidelity_episodes,
    )
    try:
        done = run_reproduction(plan, progress=bars)
    finally:
        bars.close()
    began = time.perf_counter()
    report = write_report(
        out,
        done.results,
        done.sweep_results,
        episodes=episodes,
        seed=seed,
        costs=list(costs),
        solver=done.solved.table,
        model_files=done.solved.files,
        appendix_b=done.appendix_b,
        location=done.location,
        location_note=done.location_note,
        fidelity=done.fidelity,
        fidelity_episodes=fidelity_episodes,
        timing=done.timing,
    )
    done.seconds["report"] = time.perf_counter() - began
    total = time.perf_counter() - started
    stages = ", ".join(f"{k} {v:.1f} s" for k, v in done.seconds.items())
    click.echo(
        f"wrote {report} ({len(done.results)} episode rows, {len(done.sweep_results)} sweep rows)"
    )
    models = len(done.solved.table)
    click.echo(
        f"solving: {models} models, {models - done.solved.reused} solved or fetched "
        f"from the solver cache, {done.solved.reused} reused from this folder"
    )
    for stage, (simulated, resumed) in bars.counts.items():
        click.echo(f"{stage}: {simulated} configurations simulated, {resumed} resumed")
    fresh = sum(s for s, _ in bars.counts.values()) + models - done.solved.reused
    kept = sum(r for _, r in bars.counts.values()) + done.solved.reused
    kind = "warm" if fresh == 0 else "cold" if kept == 0 else "partly warm"
    if done.fidelity is not None:
        shares = fidelity_shares(done.fidelity)
        click.echo(
            f"fidelity ({fidelity_episodes} episodes): {shares['within']} of {shares['cells']} "
            f"cells within 2 SE of the dissertation's tables; §4.3 verdicts matching the "
            f"dissertation's own: {shares['verdicts']} of {shares['findings']}"
        )
    click.echo(f"wall time {total:.1f} s, {kind} run ({stages})")
