"""The gymnasium environment: gymnasium's own checker, seeded resets, the model's
statistics, termination at terminal states and truncation."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip(
    "gymnasium", reason="the interop extra is not installed (pip install 'atepomdp[interop]')"
)

from gymnasium.utils.env_checker import check_env  # noqa: E402

from atepomdp.errors import InteropError  # noqa: E402
from atepomdp.interop.gymnasium import to_gymnasium  # noqa: E402
from atepomdp.pomdp.examples import tiger  # noqa: E402
from atepomdp.pomdp.spec import from_spec  # noqa: E402


def test_passes_gymnasiums_environment_checker():
    env = to_gymnasium(tiger(), max_steps=20, render_mode="ansi")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any complaint of the checker fails the test...
        warnings.filterwarnings("ignore", message=".*spec.*")  # ...but for not being registered
        check_env(env)
    assert env.observation_space.n == 3 and env.action_space.n == 3


def test_reset_is_seeded_and_says_nothing_yet():
    env = to_gymnasium(tiger())
    first = [env.reset(seed=s)[1]["state"] for s in range(30)]
    again = [env.reset(seed=s)[1]["state"] for s in range(30)]
    assert first == again and set(first) == {0, 1}
    observation, _ = env.reset(seed=1)
    assert observation == 2  # |Z|: nothing observed yet


def test_listening_hears_the_tiger_as_the_model_says():
    env = to_gymnasium(tiger())
    _, info = env.reset(seed=0)
    heard = []
    for _ in range(3000):
        z, r, terminated, truncated, step_info = env.step(0)
        assert r == -1.0 and not terminated and not truncated
        assert step_info["state"] == info["state"]  # listening never moves the tiger
        heard.append(z == info["state"])
    assert abs(np.mean(heard) - 0.85) < 4 * np.sqrt(0.85 * 0.15 / 3000)


def test_terminal_states_end_and_max_steps_truncate():
    chain = from_spec(
        states=["far", "near", "done"],
        actions=["go"],
        observations=["tick"],
        T={"go": {"far": "near", "near": "done", "done": "done"}},
        O={"*": "uniform"},
        R=[("go", "far", -1), ("go", "near", 5)],
        discount=1.0,
        start="far",
    )
    env = to_gymnasium(chain)
    env.reset(seed=0)
    assert env.step(0)[1:4] == (-1.0, False, False)
    assert env.step(0)[1:4] == (5.0, True, False)
    short = to_gymnasium(tiger(), max_steps=2)
    short.reset(seed=0)
    assert short.step(0)[3] is False
    assert short.step(0)[3] is True


def test_bad_arguments_are_refused():
    with pytest.raises(InteropError, match="max_steps"):
        to_gymnasium(tiger(), max_steps=0)
    env = to_gymnasium(tiger())
    with pytest.raises(InteropError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(InteropError, match="not one of"):
        env.step(7)
