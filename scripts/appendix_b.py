"""Dissertation Appendix B on the Two-Starts layout: one start-agnostic ATE-POMDP (the
trajectories of both starts H1 and H2, one indicating action per task) against one model
per start, over all 8 (start, task) intentions; prints a Markdown table.

For each intention the person walks the learned trajectory from its start; the robot
starts from b_partial(0) of its model (for the start-agnostic one: the k = 0 states of
both starts), follows the solved D policy, and after each `wait` updates its belief with
the person's move. The result is the task it indicates and the number of waits before.
The per-start column uses the model of the true start (the dissertation's trial-and-error
choice, made right). A third column gives the start-agnostic model with location
observations (move, cell), Appendix B's alternative.

    .venv/bin/python scripts/appendix_b.py [--method grid|incprune] [--time-limit S]

The default is the grid (search) method seeded with the run-time beliefs (b_full and every
b_partial(k)), which are the only beliefs the steps start from; exact incprune does not
finish on the 49-state start-agnostic model in minutes.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np

from atepomdp import layouts
from atepomdp.ate import AteError, AteModel, FullAteModel, build_ate_model, build_full_ate_model
from atepomdp.behaviours import learn_behaviours
from atepomdp.belief import DiscreteUpdater, b_full, b_partial
from atepomdp.policy import AlphaVectorPolicy
from atepomdp.solver.pomdpsolve import PomdpSolve


@dataclass(frozen=True)
class Outcome:
    """What the robot indicated (None: nothing before the trajectory ended) and when."""

    indicated: str | None
    waits: int


def solve(
    model: AteModel | FullAteModel, seeds: list[np.ndarray], method: str, time_limit: float
) -> tuple:
    """The model's alpha-vector policy and the solve's wall time (s); exits with a message
    when incprune does not finish within ``time_limit``."""
    options: dict = {"horizon": model.horizon}
    if method == "grid":
        options.update(fg_type="search", fg_beliefs=np.vstack(seeds))
    else:
        options.update(time_limit=time_limit)
    started = time.perf_counter()
    solution = PomdpSolve(method, **options).solve(model.pomdp)
    if solution.time_limited:
        raise SystemExit(
            f"{method} did not finish in {time_limit:g} s on a {model.pomdp.n_states}-state "
            "model; use --method grid"
        )
    return solution.policy, time.perf_counter() - started


def run(
    model: AteModel | FullAteModel,
    policy: AlphaVectorPolicy,
    belief: np.ndarray,
    state: int,
) -> Outcome:
    """Step the robot's policy against the person's true trajectory from ``state``."""
    p = model.pomdp
    updater = DiscreteUpdater(p)
    waits = 0
    for _ in range(model.horizon + 1):
        action = int(policy.action(belief))
        if action != model.WAIT:
            return Outcome(model.task_of(action), waits)
        if state == model.terminal:
            break
        state = int(np.argmax(p.T[model.WAIT, state]))
        z = int(np.argmax(p.O[model.WAIT, state]))
        belief = updater.update(belief, model.WAIT, z)
        waits += 1
    return Outcome(None, waits)


def full_seeds(model: FullAteModel) -> list[np.ndarray]:
    """The start-agnostic model's run-time beliefs: b_full and every b_partial(k)."""
    seeds = [model.b_full()]
    for k in range(model.horizon):
        try:
            seeds.append(model.b_partial(k))
        except AteError:  # no trajectory that long
            break
    return seeds


def per_start_seeds(model: AteModel) -> list[np.ndarray]:
    """A per-start model's run-time beliefs: b_full and every b_partial(k)."""
    longest = max(len(t) for t in model.trajectories)
    return [b_full(model), *(b_partial(model, k) for k in range(longest + 1))]


def cell(outcome: Outcome, task: str) -> str:
    """One table cell: the indicated task, right or wrong, and the waits before it."""
    if outcome.indicated is None:
        return f"none ✗ ({outcome.waits})"
    mark = "✓" if outcome.indicated == task else "✗"
    return f"{outcome.indicated} {mark} ({outcome.waits})"


def main() -> None:
    """Build, solve and step every intention; print the table and the totals."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--method", choices=["grid", "incprune"], default="grid")
    parser.add_argument("--time-limit", type=float, default=60.0, help="incprune's limit (s)")
    args = parser.parse_args()

    layout = layouts.load("two-starts")
    behaviours = learn_behaviours(layout)
    starts = layout.start_names
    agnostic = build_full_ate_model(behaviours, "D", perspectives=starts)
    located = build_full_ate_model(behaviours, "D", perspectives=starts, location_observations=True)
    per_start = {s: build_ate_model(behaviours, s, "D") for s in starts}

    policies, times = {}, {}
    for key, model in (("agnostic", agnostic), ("located", located)):
        policies[key], times[key] = solve(model, full_seeds(model), args.method, args.time_limit)
    for s, model in per_start.items():
        policies[s], times[s] = solve(model, per_start_seeds(model), args.method, args.time_limit)

    rows, results = [], {"agnostic": [], "per_start": [], "located": []}
    for s in starts:
        for task in layout.tasks:
            trajectory = behaviours.of(s, task)
            one = run(
                agnostic, policies["agnostic"], agnostic.b_partial(0), agnostic.state(task, 0, s)
            )
            own = per_start[s]
            two = run(own, policies[s], b_partial(own, 0), own.state(task, 0))
            loc = run(located, policies["located"], located.b_partial(0), located.state(task, 0, s))
            for key, outcome in (("agnostic", one), ("per_start", two), ("located", loc)):
                results[key].append((outcome, task))
            rows.append(
                f"| {s} | {task} | {' '.join(trajectory.labels)} | {cell(one, task)} "
                f"| {cell(two, task)} | {cell(loc, task)} |"
            )

    def total(key: str) -> str:
        """Correct intentions and mean waits of one column."""
        right = sum(o.indicated == t for o, t in results[key])
        mean = np.mean([o.waits for o, _ in results[key]])
        return f"**{right}/{len(results[key])}**, mean {mean:.2f} waits"

    sizes = (
        f"{agnostic.pomdp.n_states} states, {agnostic.pomdp.n_observations} obs.",
        " + ".join(f"{m.pomdp.n_states}" for m in per_start.values())
        + f" states, {per_start[starts[0]].pomdp.n_observations} obs.",
        f"{located.pomdp.n_states} states, {located.pomdp.n_observations} obs.",
    )
    print("## Appendix B: Two-Starts, one start-agnostic model versus one model per start\n")
    print(
        "Cells: indicated task, ✓/✗, (waits before indicating). D models, "
        f"solved with {args.method} at horizon longest trajectory + 2.\n"
    )
    print(
        "| start | task | trajectory | start-agnostic model | model per start "
        "| start-agnostic, location obs. |"
    )
    print("|---|---|---|---|---|---|")
    print("\n".join(rows))
    print(f"| **all** | | | {total('agnostic')} | {total('per_start')} | {total('located')} |")
    print(f"| size | | | {sizes[0]} | {sizes[1]} | {sizes[2]} |")
    print(
        f"| solve time | | | {times['agnostic']:.2f} s "
        f"| {' + '.join(f'{times[s]:.2f}' for s in starts)} s | {times['located']:.2f} s |"
    )


if __name__ == "__main__":
    main()
