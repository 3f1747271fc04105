"""`atepomdp build LAYOUT --variant D|S --out DIR`: one `.POMDP` per perspective plus a
`manifest.json` naming each file's perspective, trajectories and state map.

For S the model of each perspective holds every task from there (the online phase
builds the models of fewer remaining tasks on demand). `--full` writes instead the one
model holding every perspective's trajectories (`LAYOUT-V-full.POMDP`);
`--location-observations` makes the observations (move, cell) pairs (files end `-loc`).
`--behaviours FILE` (from `atepomdp learn`) builds them of the paths people took: the most
frequent path per (perspective, task), the Q-learned one where nobody walked the pair.
`--robust` builds instead the robust models of several paths per (perspective, task), one
belief over them: every observed path with its frequency (with `--behaviours`), else every
shortest path with equal probability (files end `-robust`).
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from atepomdp.ate.model import VARIANTS, AteModel
from atepomdp.cli.options import layout_argument
from atepomdp.errors import AtepomdpError
from atepomdp.layouts import Layout


@click.command("build")
@layout_argument
@click.option(
    "--variant",
    type=click.Choice(VARIANTS),
    default="D",
    show_default=True,
    help="Dynamic (human_X indicating actions) or static (assist_X) models.",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    required=True,
    help="Folder for the .POMDP files and manifest.json (created if missing).",
)
@click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Seed of the Q-learning that learns the person's trajectories.",
)
@click.option(
    "--full",
    is_flag=True,
    help="One model holding the trajectories of every perspective instead of one each.",
)
@click.option(
    "--location-observations",
    is_flag=True,
    help="Observe (move, cell the person then stands in) instead of the move alone.",
)
@click.option(
    "--behaviours",
    "behaviours_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="A behaviours file of observed paths (atepomdp learn): the most frequent path "
    "per (perspective, task) instead of the Q-learned one.",
)
@click.option(
    "--robust",
    is_flag=True,
    help="Robust models of several paths per (perspective, task): the observed ones with "
    "their frequencies (--behaviours), else every shortest path.",
)
@click.pass_context
def command(
    ctx: click.Context,
    layout: Layout,
    variant: str,
    out_dir: Path,
    seed: int,
    full: bool,
    location_observations: bool,
    behaviours_path: Path | None,
    robust: bool,
) -> None:
    """Build the ATE-POMDP of every perspective of LAYOUT (a shipped name or a file)."""
    if robust and (full or location_observations):
        raise click.UsageError("--robust builds per-perspective models of moves only")
    from atepomdp import _io
    from atepomdp.ate import build_ate_model, build_full_ate_model
    from atepomdp.behaviours import QLearningConfig, learn_behaviours
    from atepomdp.formats import write_pomdp

    quiet = (ctx.obj or {}).get("verbosity", 0) < 0
    behaviours = learn_behaviours(layout, QLearningConfig(seed=seed))
    q_learned: list[tuple[str, str]] = []
    distribution = None
    if behaviours_path is not None:
        from atepomdp.play.heldout import observed_distribution
        from atepomdp.play.observed import most_frequent_behaviours, read_observed

        observed = read_observed(behaviours_path)
        if robust:
            distribution, _ = observed_distribution(observed, behaviours)
        behaviours, q_learned = most_frequent_behaviours(observed, behaviours)
        if not quiet and robust:
            click.echo(
                f"{behaviours_path}: every observed path for "
                f"{len(behaviours) - len(q_learned)} of {len(behaviours)} (perspective, task) "
                f"pairs, with its frequency; Q-learned for {len(q_learned)}"
            )
        elif not quiet:
            click.echo(
                f"{behaviours_path}: the most frequent observed path for "
                f"{len(behaviours) - len(q_learned)} of {len(behaviours)} (perspective, task) "
                f"pairs; Q-learned for {len(q_learned)}"
            )
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise AtepomdpError(f"cannot create {out_dir}: {exc.strerror or exc}") from None
    models = []
    built: list[tuple[str, AteModel]]
    suffix = "-loc" if location_observations else "-robust" if robust else ""
    if robust:
        from atepomdp.ate.build import robust_ate_model
        from atepomdp.behaviours import path_distribution

        if distribution is None:
            distribution = path_distribution(behaviours, every_shortest=True)
        built = [
            (p, robust_ate_model(layout, distribution, p, variant)) for p in layout.perspectives()
        ]
    elif full:
        built = [
            (
                "full",
                build_full_ate_model(
                    behaviours, variant, location_observations=location_observations
                ),
            )
        ]
    else:
        built = [
            (
                p,
                build_ate_model(
                    behaviours, p, variant, location_observations=location_observations
                ),
            )
            for p in layout.perspectives()
        ]
    for perspective, model in built:
        path = out_dir / f"{layout.name}-{variant}-{perspective}{suffix}.POMDP"
        write_pomdp(model.pomdp, path)
        models.append({"file": path.name, **model.manifest()})
        if not quiet:
            p = model.pomdp
            click.echo(
                f"{path}: {p.n_states} states, {p.n_actions} actions, "
                f"{p.n_observations} observations, horizon {model.horizon}"
            )
    manifest = {
        "layout": layout.name,
        "source": str(layout.source),
        "variant": variant,
        "seed": seed,
        "full": full,
        "location_observations": location_observations,
        "robust": robust,
        "behaviours": str(behaviours_path) if behaviours_path is not None else "q-learning",
        "q_learned_pairs": [list(pair) for pair in q_learned] if behaviours_path else None,
        "models": models,
    }
    _io.write_text(out_dir / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    if not quiet:
        click.echo(f"{out_dir / 'manifest.json'}: {len(models)} models")
