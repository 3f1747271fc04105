"""`atepomdp trace LAYOUT --perspective P --task X`: Algorithm 5 on one model, belief by belief.

The person does task X from perspective P; the robot starts with ``b_partial`` (the states
k actions into every trajectory) or ``b_full`` (every non-terminal state) and follows the
solved policy of P's ATE-POMDP (``--no-policy``: it waits until the trajectory ends, no
solver needed). After each observation it prints the belief's support; ``--png`` draws
one panel per step with a bar per trajectory state (the dissertation's figures 4.1/4.2).
``--location-observations`` builds the model with (move, cell) observations.

``--full`` traces the full ATE-POMDP of every perspective instead: the belief
starts over P's trajectories, or with ``--anywhere`` over every perspective's (the robot
does not know where the person stands, as after Appendix B's two starts); the PNG then
has one bar per trajectory, its total belief.
"""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from atepomdp import _io
from atepomdp.ate.beliefs import BELIEFS, b_full, b_partial
from atepomdp.ate.model import VARIANTS, AteModel
from atepomdp.cli.options import ate_method_option, layout_argument, pomdp_solve_option
from atepomdp.layouts import Layout
from atepomdp.pomdp.belief import support
from atepomdp.pomdp.protocols import Policy
from atepomdp.pomdp.stepthrough import Step, stepthrough


class _WaitUntilDone:
    """The policy of ``--no-policy``: always ``wait``."""

    def action(self, b: np.ndarray) -> int:
        """Wait."""
        return 0


@click.command("trace")
@layout_argument
@click.option(
    "--perspective",
    "-p",
    default=None,
    help="Where the person stands (a start or an object; default: the first start).",
)
@click.option("--task", "-t", required=True, help="The object the person goes for.")
@click.option(
    "--belief",
    type=click.Choice(BELIEFS),
    default="partial",
    show_default=True,
    help="The robot's initial belief.",
)
@click.option(
    "--k",
    "k",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Moves the person has made already when the robot starts.",
)
@click.option("--variant", type=click.Choice(VARIANTS), default="D", show_default=True)
@click.option(
    "--policy/--no-policy",
    default=True,
    show_default=True,
    help="Follow the solved policy, or just wait until the trajectory ends.",
)
@click.option(
    "--png",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Draw the beliefs, one panel per step.",
)
@ate_method_option
@pomdp_solve_option
@click.option(
    "--location-observations",
    is_flag=True,
    help="Observe the person's (move, cell after the move), e.g. left_r2c1.",
)
@click.option(
    "--full",
    is_flag=True,
    help="Trace the full ATE-POMDP of every perspective (one model for the layout).",
)
@click.option(
    "--anywhere",
    is_flag=True,
    help="With --full: the belief starts over every perspective, not only P's.",
)
def command(
    layout: Layout,
    perspective: str | None,
    task: str,
    belief: str,
    k: int,
    variant: str,
    policy: bool,
    png: Path | None,
    method: str,
    binary: str | None,
    location_observations: bool,
    full: bool,
    anywhere: bool,
) -> None:
    """Trace the belief of P's ATE-POMDP while the person does TASK."""
    from atepomdp.ate.build import build_ate_model, build_full_ate_model
    from atepomdp.behaviours import learn_behaviours

    if anywhere and not full:
        raise click.BadParameter("--anywhere needs --full", param_hint="--anywhere")
    perspective = perspective or layout.start_names[0]
    if perspective not in layout.perspectives():
        raise click.BadParameter(
            f"{perspective!r} is no start or object of {layout.name} "
            f"(perspectives: {', '.join(layout.perspectives())})",
            param_hint="--perspective",
        )
    behaviours = learn_behaviours(layout)
    if full:
        model = build_full_ate_model(
            behaviours, variant, location_observations=location_observations
        )
    else:
        model = build_ate_model(
            behaviours, perspective, variant, location_observations=location_observations
        )
    if task not in model.tasks or task == perspective:
        raise click.BadParameter(
            f"{task!r} is not a task from {perspective} (tasks: {', '.join(model.tasks)})",
            param_hint="--task",
        )
    length = len(behaviours.of(perspective, task))
    if k > length:
        raise click.BadParameter(
            f"the trajectory {perspective}->{task} has {length} moves", param_hint="--k"
        )
    tasks, where = None, None  # the model's own perspective, every task from there
    if full and anywhere:
        tasks = list(model.tasks)
    elif full:
        tasks, where = [t for t in model.tasks if t != perspective], [perspective]
    b0 = b_partial(model, k, tasks, where) if belief == "partial" else b_full(model, tasks, where)
    s0 = model.state(task, k, perspective)
    if policy:
        from atepomdp.ate.planning import solver_for

        chooser: Policy = solver_for(method, binary=binary)(model)
    else:
        chooser = _WaitUntilDone()
    steps = list(stepthrough(model.pomdp, chooser, b0, s0=s0, rng=np.random.default_rng(0)))
    states = model.pomdp.states
    click.echo(
        f"{layout.name}: perspective {perspective}, the person does {task} "
        f"({' '.join(behaviours.of(perspective, task).labels)}), b_{belief}, k = {k}"
        + (", location observations" if location_observations else "")
        + (f", full model ({len(model.pomdp.states)} states)" if full else "")
        + (", from every perspective" if anywhere else "")
    )
    click.echo(f"b0: {_shown(b0, states)}")
    for step in steps:
        action = model.pomdp.actions[step.a]
        z = model.pomdp.observations[step.z]
        click.echo(f"t={step.t}: {action}, saw {z} -> {_shown(step.bp, states)}")
        if step.a != 0:
            verdict = "right" if model.task_of(step.a) == task else "wrong"
            if variant == "S":
                verdict = "safe" if model.task_of(step.a) != task else "a collision"
            click.echo(f"  {action} is {verdict}")
            break
    if png is not None:
        title = f"{layout.name} {perspective}->{task}, b_{belief}" + (
            ", full model" if full else ""
        )
        _draw(model, b0, steps, png, title)
        click.echo(f"wrote {png}")


def _shown(b: np.ndarray, states: list[str]) -> str:
    """The belief's support as `state:p` pairs (at most 8, then a count)."""
    items = list(support(b, states).items())
    text = " ".join(f"{s}:{p:.3f}" for s, p in items[:8])
    return text + (f" (+{len(items) - 8} more)" if len(items) > 8 else "")


def _draw(model: AteModel, b0: np.ndarray, steps: list[Step], path: Path, title: str) -> None:
    """One bar chart per belief (b0, then after each observation), written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    beliefs = [b0]
    labels = ["initial belief"]
    for step in steps:
        if step.a != 0:
            break
        beliefs.append(step.bp)
        labels.append(f"after {model.pomdp.observations[step.z]} (t={step.t})")
    palette = plt.get_cmap("tab10")
    per_trajectory = model.full
    if per_trajectory:  # hundreds of states: one bar per trajectory, its total belief
        names = [model.trajectory_name(i) for i in range(len(model.trajectories))]
        groups = np.repeat(np.arange(len(names)), [len(t) + 1 for t in model.trajectories])
        bars = [
            np.bincount(groups, weights=b[: len(groups)], minlength=len(names)) for b in beliefs
        ]
        colours = [palette(list(model.tasks).index(t.task) % 10) for t in model.trajectories]
    else:
        names = model.pomdp.states[:-1]  # the terminal state is never believed here
        bars = [b[: len(names)] for b in beliefs]
        colours = []
        for i, t in enumerate(model.trajectories):
            colours += [palette(i % 10)] * (len(t) + 1)
    fig, axes = plt.subplots(
        len(beliefs),
        1,
        figsize=(max(6, 0.32 * len(names)), 1.9 * len(beliefs)),
        sharex=True,
        squeeze=False,
    )
    for ax, heights, label in zip(axes[:, 0], bars, labels, strict=True):
        ax.bar(range(len(names)), heights, color=colours)
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("b(trajectory)" if per_trajectory else "b(s)")
        ax.set_title(label, fontsize=9, loc="left")
    axes[-1, 0].set_xticks(range(len(names)))
    axes[-1, 0].set_xticklabels(names, rotation=90, fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        _io.write_png(path, fig, dpi=100, metadata={"Software": None})
    finally:
        plt.close(fig)
