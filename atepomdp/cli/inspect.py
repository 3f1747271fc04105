"""`atepomdp inspect FILE`: what is in a `.POMDP`, `.alpha` or `.pg` file.

`.POMDP`: sizes, sparsity (non-zeros of T and O), the start belief, the trajectories its
header names, and validation problems. `.alpha`: vectors, per-action counts, the value
range, and with `--pomdp` the value and best action at that file's start belief. `.pg`:
nodes, per-action counts and impossible observations.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import click
import numpy as np

from atepomdp.errors import AtepomdpError
from atepomdp.pomdp.model import TabularPOMDP

_KINDS = {"pomdp": "pomdp", "alpha": "alpha", "pg": "pg"}


def _kind(path: Path) -> str | None:
    """pomdp / alpha / pg from the extension (``.alpha12`` / ``.pg12`` of -save_all too)."""
    match = re.fullmatch(r"\.(pomdp|alpha|pg)[0-9]*", path.suffix.lower())
    if match is None or (match.group(1) == "pomdp" and path.suffix.lower() != ".pomdp"):
        return None
    return _KINDS[match.group(1)]


@click.command("inspect")
@click.argument("file", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option(
    "--pomdp",
    "pomdp_file",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="The model an .alpha/.pg file belongs to: action and observation names, "
    "and (for .alpha) the value at its start belief.",
)
def command(file: Path, pomdp_file: Path | None) -> None:
    """Describe FILE (.POMDP, .alpha or .pg)."""
    kind = _kind(file)
    if kind is None:
        raise click.BadParameter(f"{file} is not a .POMDP, .alpha or .pg file", param_hint="FILE")
    if kind == "pomdp":
        if pomdp_file is not None:
            raise click.BadParameter("only for .alpha and .pg files", param_hint="--pomdp")
        _inspect_pomdp(file)
        return
    model = None
    if pomdp_file is not None:
        from atepomdp.formats import read_pomdp

        model = read_pomdp(pomdp_file)
    if kind == "alpha":
        _inspect_alpha(file, model)
    else:
        _inspect_pg(file, model)


def _inspect_pomdp(path: Path) -> None:
    """Sizes, sparsity, start belief, header trajectories, validation problems."""
    from atepomdp.formats import read_pomdp

    m = read_pomdp(path)
    click.echo(f"file: {path}")
    click.echo(
        f"states: {m.n_states}  actions: {m.n_actions}  "
        f"observations: {m.n_observations}  discount: {m.discount:g}"
    )
    for label, array in (("T", m.T), ("O", m.O), ("R", m.R)):
        nnz = int(np.count_nonzero(array))
        click.echo(f"{label}: {nnz} non-zero of {array.size} ({100 * nnz / array.size:.1f}%)")
    support = np.flatnonzero(m.start)
    shown = ", ".join(f"{m.states[s]} {m.start[s]:.6g}" for s in support[:12])
    more = f", ... ({len(support) - 12} more)" if len(support) > 12 else ""
    click.echo(f"start belief ({len(support)} of {m.n_states} states): {shown}{more}")
    about = [
        line
        for line in m.header
        if re.match(r"(layout|perspective|variant|rewards|preference):", line)
    ]
    for line in about:
        click.echo(line)
    trajectories = [line for line in m.header if line.startswith("trajectory ")]
    if trajectories:
        click.echo(f"trajectories ({len(trajectories)}):")
        for line in trajectories:
            click.echo(f"  {line[len('trajectory ') :]}")
    else:
        click.echo("trajectories: none named in the header")
    problems = m.problems()
    if problems:
        click.echo(f"validation: {len(problems)} problems")
        for problem in problems:
            click.echo(f"  {problem}")
        raise AtepomdpError(f"{path} is not a proper POMDP")
    click.echo("validation: ok")


def _action_names(model: TabularPOMDP | None, count: int) -> list[str]:
    """The model's action names, or a0, a1, ... without a model."""
    if model is None:
        return [f"a{i}" for i in range(count)]
    return list(model.actions)


def _per_action(actions: np.ndarray, names: list[str]) -> str:
    """``name count`` per action, in action order."""
    counts = Counter(int(a) for a in actions)
    return ", ".join(f"{names[a] if a < len(names) else a} {counts[a]}" for a in sorted(counts))


def _inspect_alpha(path: Path, model: TabularPOMDP | None) -> None:
    """Vectors, per-action counts, value range, value and action at the start belief."""
    from atepomdp.formats import read_alpha
    from atepomdp.pomdp.policy import AlphaVectorPolicy

    alpha = read_alpha(path)
    n_names = int(alpha.actions.max()) + 1
    if model is not None:
        if model.n_states != alpha.n_states:
            raise AtepomdpError(
                f"{path} has {alpha.n_states} values per vector but the "
                f"model has {model.n_states} states"
            )
        if n_names > model.n_actions:
            raise AtepomdpError(
                f"{path} uses action {n_names - 1} but the model has {model.n_actions} actions"
            )
    names = _action_names(model, n_names)
    click.echo(f"file: {path}")
    click.echo(f"vectors: {len(alpha.actions)}  states: {alpha.n_states}")
    click.echo(f"per action: {_per_action(alpha.actions, names)}")
    click.echo(f"values: {alpha.vectors.min():.6g} to {alpha.vectors.max():.6g}")
    if model is not None:
        policy = AlphaVectorPolicy(alpha.vectors, alpha.actions, names)
        click.echo(
            f"at the start belief: value {policy.value(model.start):.6g}, "
            f"best action {policy.action_name(model.start)}"
        )


def _inspect_pg(path: Path, model: TabularPOMDP | None) -> None:
    """Nodes, per-action counts and impossible observations of a policy graph."""
    from atepomdp.formats import read_pg
    from atepomdp.pomdp.policy import IMPOSSIBLE

    pg = read_pg(path)
    n_z = pg.successors.shape[1]
    if model is not None and model.n_observations != n_z:
        raise AtepomdpError(
            f"{path} has {n_z} successors per node but the model has "
            f"{model.n_observations} observations"
        )
    names = _action_names(model, int(pg.actions.max()) + 1)
    z_names = list(model.observations) if model is not None else [f"z{i}" for i in range(n_z)]
    click.echo(f"file: {path}")
    click.echo(f"nodes: {len(pg.nodes)}  observations: {n_z}")
    click.echo(f"per action: {_per_action(pg.actions, names)}")
    impossible = pg.successors == IMPOSSIBLE
    total = int(impossible.sum())
    per_z = ", ".join(
        f"{z_names[z]} {int(impossible[:, z].sum())}" for z in range(n_z) if impossible[:, z].any()
    )
    click.echo(
        f"impossible observations: {total} of {impossible.size}" + (f" ({per_z})" if per_z else "")
    )
