"""`atepomdp learn --from FILE... --out behaviours.json`: the paths people took in play
recordings, per (perspective, task), with their counts and frequencies.

The file's format is `atepomdp.play.observed`'s; `atepomdp build LAYOUT --behaviours
behaviours.json` builds the ATE models of the most frequent path per pair (`--robust`: of
every path with its frequency). `--held-out SHARE` learns from the first episodes only
and compares, on the rest, the robust model of the observed paths with the dissertation's
Q-learned one (`atepomdp.play.heldout`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

if TYPE_CHECKING:
    from atepomdp.play.observed import ObservedBehaviours


@click.command("learn")
@click.option(
    "--from",
    "sources",
    type=click.Path(dir_okay=False, path_type=Path),
    multiple=True,
    required=True,
    help="A play recording (JSON Lines); give several with --from each.",
)
@click.option(
    "--out",
    "out_path",
    type=click.Path(dir_okay=False, path_type=Path),
    required=True,
    help="The behaviours file to write (JSON).",
)
@click.option(
    "--held-out",
    type=click.FloatRange(min=0.0, max=1.0, min_open=True, max_open=True),
    default=None,
    help="Learn from the first episodes only and hold out this share of the last ones, "
    "on which the model of the observed paths and the Q-learned model are compared "
    "(indications, right ones, thinking time, resets).",
)
@click.option(
    "--comparison",
    "comparison_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="With --held-out: write the comparison's rows (one per task and model) here (CSV).",
)
@click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="With --held-out: seed of the Q-learning of the model compared with.",
)
@click.pass_context
def command(
    ctx: click.Context,
    sources: tuple[Path, ...],
    out_path: Path,
    held_out: float | None,
    comparison_path: Path | None,
    seed: int,
) -> None:
    """Count the paths participants took per (perspective, task) in the recordings."""
    from atepomdp.play.observed import learn_paths, write_observed
    from atepomdp.play.record import read_records

    if comparison_path is not None and held_out is None:
        raise click.UsageError("--comparison needs --held-out")
    quiet = (ctx.obj or {}).get("verbosity", 0) < 0
    records = [record for source in sources for record in read_records(source)]
    testing: list[dict[str, object]] = []
    if held_out is not None:
        from atepomdp.play.heldout import split_records

        records, testing = split_records(records, held_out)
    observed = learn_paths(records, [str(s) for s in sources])
    write_observed(out_path, observed)
    if testing:
        _compare(observed, testing, comparison_path, seed, quiet)
    if quiet:
        return
    for perspective, task in observed.pairs():
        paths = observed.paths(perspective, task)
        total = sum(count for _, count in paths)
        best, count = paths[0]
        click.echo(
            f"{perspective} -> {task}: {len(paths)} path(s) in {total} walk(s); most frequent "
            f"({count}/{total}): {' '.join(best)}"
        )
    click.echo(
        f"{out_path}: {len(observed.pairs())} (perspective, task) pairs from "
        f"{observed.episodes} episode(s) on {observed.layout.name}"
    )


def _compare(
    observed: ObservedBehaviours,
    testing: list[dict[str, object]],
    comparison_path: Path | None,
    seed: int,
    quiet: bool,
) -> None:
    """The held-out comparison: its table on stdout, its rows in ``comparison_path``."""
    from atepomdp import _io
    from atepomdp.behaviours import QLearningConfig, learn_behaviours
    from atepomdp.play.heldout import compare_held_out, summarise_comparison

    q_learned = learn_behaviours(observed.layout, QLearningConfig(seed=seed))
    frame = compare_held_out(q_learned, observed, testing)
    if comparison_path is not None:
        _io.write_csv(comparison_path, frame)
    if quiet:
        return
    click.echo(
        f"held out: {len(testing)} episode(s), learned from {observed.episodes}; "
        "each task the person did, watched from its first move:"
    )
    click.echo(
        f"{'model':<10} {'tasks':>5}  {'indicated':>18}  {'right':>18}  "
        f"{'thinking':>18}  {'resets':>18}"
    )
    for row in summarise_comparison(frame).to_dict("records"):
        shares = [
            f"{row[k]:.2f} [{row[k + '_low']:.2f}, {row[k + '_high']:.2f}]"
            for k in ("indicated", "right", "thinking", "lost")
        ]
        click.echo(
            f"{row['model']:<10} {row['segments']:>5}  " + "  ".join(f"{s:>18}" for s in shares)
        )
    if comparison_path is not None:
        click.echo(f"{comparison_path}: one row per task and model")
