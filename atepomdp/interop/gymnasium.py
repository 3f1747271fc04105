"""A tabular POMDP as a gymnasium environment, for reinforcement-learning baselines (needs
the ``interop`` extra).

``to_gymnasium(model, max_steps=None)`` is a ``gymnasium.Env`` whose actions are
``Discrete(|A|)`` (the model's action indices) and whose observations are
``Discrete(|Z| + 1)``: the model's observation indices, and ``|Z|`` ("nothing observed
yet") as the observation of ``reset``, since a POMDP emits its first observation only
after the first action. ``reset(seed=...)`` draws the hidden start state from the start
belief with the environment's seeded generator; ``step(a)`` draws s' from T and z from O
(the same draws as `stepthrough`) and pays R[a, s]. An episode is *terminated* when it
enters a terminal state (absorbing, reward 0 under every action: ``terminal_states``),
*truncated* after ``max_steps`` steps (None: never). ``info["state"]`` is the hidden
state's index, for debugging only; a fair agent does not read it. ``render_mode="ansi"``
renders the last step as text.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from atepomdp.errors import InteropError
from atepomdp.interop import require
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.pomdp.stepthrough import draw, sample_step, terminal_states

if TYPE_CHECKING:
    from gymnasium import Env

#: An action or observation index as the environment takes and gives it: a Python int, or
#: a numpy integer (what gymnasium's ``Discrete`` spaces sample).
Index = int | np.integer[Any]


def to_gymnasium(
    model: TabularPOMDP, max_steps: int | None = None, render_mode: str | None = None
) -> Env[Index, Index]:
    """A ``gymnasium.Env`` that simulates ``model`` (see the module's doc)."""
    model.validate()
    if max_steps is not None and (isinstance(max_steps, bool) or int(max_steps) < 1):
        raise InteropError(f"max_steps must be a positive integer or None, got {max_steps!r}")
    if render_mode not in (None, "ansi"):
        raise InteropError(f"render_mode must be None or 'ansi', got {render_mode!r}")
    return _environment_class()(model, max_steps, render_mode)


@functools.cache
def _environment_class() -> Callable[[TabularPOMDP, int | None, str | None], Env[Index, Index]]:
    """The environment class, built once gymnasium is importable."""
    require("gymnasium", "gymnasium")
    from gymnasium import Env, spaces

    class PomdpEnv(Env[Index, Index]):
        """A tabular POMDP's hidden-state simulation behind gymnasium's interface."""

        metadata = {"render_modes": ["ansi"], "render_fps": 1}  # noqa: RUF012 - gymnasium's convention

        def __init__(
            self, model: TabularPOMDP, max_steps: int | None, render_mode: str | None
        ) -> None:
            self.model = model
            self.max_steps = None if max_steps is None else int(max_steps)
            self.render_mode = render_mode
            self.action_space = spaces.Discrete(model.n_actions)
            self.observation_space = spaces.Discrete(model.n_observations + 1)
            self.nothing_yet = model.n_observations
            self._terminal = set(terminal_states(model))
            self._start = np.asarray(model.start, dtype=float)
            self._state: int | None = None
            self._steps = 0
            self._last = ""

        def reset(
            self, *, seed: int | None = None, options: dict[str, Any] | None = None
        ) -> tuple[int, dict[str, Any]]:
            super().reset(seed=seed)
            self._state = draw(self.np_random, self._start)
            self._steps = 0
            self._last = f"start in {self.model.states[self._state]}"
            return self.nothing_yet, {"state": self._state}

        def step(self, action: Any) -> tuple[int, float, bool, bool, dict[str, Any]]:
            if self._state is None:
                raise InteropError("call reset() before step()")
            a = int(action)
            if not self.action_space.contains(a):
                raise InteropError(f"action {action!r} is not one of 0..{self.model.n_actions - 1}")
            s = self._state
            sp, z, r = sample_step(self.model, s, a, self.np_random)
            self._state = sp
            self._steps += 1
            terminated = sp in self._terminal
            truncated = (
                self.max_steps is not None and self._steps >= self.max_steps and not terminated
            )
            self._last = (
                f"t={self._steps}: {self.model.states[s]} --{self.model.actions[a]}--> "
                f"{self.model.states[sp]}, saw {self.model.observations[z]}, reward {r:g}"
            )
            return z, r, terminated, truncated, {"state": sp}

        def render(self) -> str | None:
            return self._last if self.render_mode == "ansi" else None

    return PomdpEnv
