"""`atepomdp reproduce`: every experiment of chapter 4, then tables, figures and report.md.

Runs are resumable: each finished configuration is stored under OUT/runs, so running
the command again (or after an interruption) only does what is missing, and the
solver cache makes the models free the second time.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from atepomdp.ate.planning import EXACT_BUDGET_SECONDS
from atepomdp.cli.options import FINITE_SECONDS, MAX_EPISODES, jobs_option
from atepomdp.experiment.grid import LAYOUTS, Configuration

if TYPE_CHECKING:
    from atepomdp.experiment.folder import Claim


MAX_COSTS = 1000  # the sweep simulates every robot configuration once per cost


def _costs(ctx: click.Context, param: click.Parameter, value: str) -> tuple[int, ...]:
    """Parse `0..10` or `0,1,5`: whole, non-negative collision costs."""
    try:
        if ".." in value:
            low, high = (int(p) for p in value.split("..", 1))
            if low > high:
                raise click.BadParameter(
                    f"{value!r}: the range is empty (A..B needs A <= B, e.g. {high}..{low})"
                )
            if high - low >= MAX_COSTS:
                raise click.BadParameter(f"{value!r}: at most {MAX_COSTS} costs")
            costs = tuple(range(low, high + 1))
        else:
            costs = tuple(int(p) for p in value.split(",") if p.strip())
    except ValueError:
        raise click.BadParameter(f"{value!r}: expected A..B or a comma list of integers") from None
    if not costs:
        raise click.BadParameter(f"{value!r}: give at least one cost")
    if min(costs) < 0:
        raise click.BadParameter(f"{value!r}: costs must be >= 0, not {min(costs)}")
    if len(set(costs)) > MAX_COSTS:
        raise click.BadParameter(f"{value!r}: at most {MAX_COSTS} costs")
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
    type=click.IntRange(min=1, max=MAX_EPISODES),
    default=20,
    show_default=True,
    help="Episodes per configuration (a whole number).",
)
@click.option(
    "--layouts",
    "layouts",
    multiple=True,
    callback=_layouts,
    help="Layouts to run (default: all six), e.g. --layouts sample,5x5a.",
)
@jobs_option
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
    type=FINITE_SECONDS,
    default=EXACT_BUDGET_SECONDS,
    show_default=True,
    help="Forecast CPU seconds of exact incprune per model above which the grid method "
    "is used instead (it gives the same values and actions at every belief the robots "
    "meet) "
    "(finite, at least 0.1; there is no 'no limit').",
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
@click.option(
    "--force",
    is_flag=True,
    help="Write into OUT even though it holds files but was not made by this command "
    "(files of the same names are replaced).",
)
@click.option(
    "--cache/--no-cache",
    default=True,
    show_default=True,
    help="Keep solved models in the solver cache ($ATEPOMDP_CACHE, else ~/.cache/atepomdp); "
    "--no-cache solves into a private cache removed at the end.",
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
    force: bool,
    cache: bool,
) -> None:
    """Run chapter 4's experiments and write tables, figures and report.md into OUT.

    OUT gets a manifest (reproduction.json) naming the run and every file it wrote; a
    folder that holds other files is refused without --force, files an earlier run wrote
    that this one no longer makes are removed, and a second run into the same OUT stops
    at once while the first holds it.
    """
    from atepomdp.experiment.folder import claim

    with claim(out, force=force) as held, _solver_cache(cache):
        runs = (episodes, fidelity_episodes)
        _reproduce(ctx, held, out, runs, layouts, jobs, seed, costs, budget, location)


@contextlib.contextmanager
def _solver_cache(shared: bool) -> Iterator[None]:
    """The shared solver cache, or (``shared`` False) a private one removed afterwards:
    $ATEPOMDP_CACHE names it for this process and its workers."""
    if shared:
        yield
        return
    from atepomdp._lifetime import temporary_folder
    from atepomdp.solver.cache import ENV_CACHE

    before = os.environ.get(ENV_CACHE)
    with temporary_folder(prefix="atepomdp-cache-") as folder:
        os.environ[ENV_CACHE] = str(folder)
        try:
            yield
        finally:
            if before is None:
                os.environ.pop(ENV_CACHE, None)
            else:
                os.environ[ENV_CACHE] = before


def _reproduce(
    ctx: click.Context,
    held: Claim,
    out: Path,
    runs: tuple[int, int],
    layouts: tuple[str, ...],
    jobs: int,
    seed: int,
    costs: tuple[int, ...],
    budget: float,
    location: bool,
) -> None:
    """Every stage, the report, and the manifest of what was written; ``runs`` is the
    episodes of the tables and of the fidelity comparison."""
    episodes, fidelity_episodes = runs
    from atepomdp import __version__, _io
    from atepomdp.experiment.reproduction import Plan, results_version, run_reproduction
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
    with _io.recording() as written:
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
            jobs=jobs,
        )
        done.seconds["report"] = time.perf_counter() - began
    facts = {
        "command": "atepomdp reproduce",
        "package_version": __version__,
        "results_version": results_version(),
        "plan": {
            "layouts": list(layouts),
            "episodes": episodes,
            "seed": seed,
            "collision_costs": list(costs),
            "solve_budget": budget,
            "location_study": location,
            "fidelity_episodes": fidelity_episodes,
        },
    }
    removed = held.finish([*written, *done.files], facts)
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
    if removed:
        click.echo(f"removed {len(removed)} files an earlier run wrote that this one does not")
    if done.fidelity is not None:
        shares = fidelity_shares(done.fidelity)
        click.echo(
            f"fidelity ({fidelity_episodes} episodes): {shares['within']} of {shares['cells']} "
            f"cells within 2 SE of the dissertation's tables; §4.3 verdicts matching the "
            f"dissertation's own: {shares['verdicts']} of {shares['findings']}"
        )
    click.echo(f"wall time {total:.1f} s, {kind} run ({stages})")
