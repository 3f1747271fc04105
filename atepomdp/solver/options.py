"""pomdp-solve's options: each checked when a `PomdpSolve` is made, and put on its command line.

`validate(name, value)` returns an option's value as it will be run (a float, a word, an
`AlphaVectors`, an array of beliefs) or raises `SolverOptionError` naming the option;
`arguments(...)` is the command line after the binary, with the run folder's file names.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from atepomdp.errors import SolverOptionError
from atepomdp.pomdp.policy import AlphaVectors

STOP_CRITERIA = ("exact", "weak", "bellman")
FG_TYPES = ("simplex", "pairwise", "search", "initial")

# file names inside the run folder: short, fixed, free of anything the C side could trip on
MODEL_NAME = "m.POMDP"
PREFIX = "out"
TERMINAL_NAME = "t.alpha"
BELIEFS_NAME = "b.belief"


def _number(
    name: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    strict_low: bool = False,
) -> float:
    """A float option within bounds, or a SolverOptionError naming it."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise SolverOptionError(f"option {name!r}: expected a number, got {value!r}") from None
    if math.isnan(number) or math.isinf(number):
        raise SolverOptionError(f"option {name!r}: expected a finite number, got {value!r}")
    if low is not None and (number < low or (strict_low and number == low)):
        sign = ">" if strict_low else ">="
        raise SolverOptionError(f"option {name!r}: must be {sign} {low}, got {value!r}")
    if high is not None and number > high:
        raise SolverOptionError(f"option {name!r}: must be <= {high}, got {value!r}")
    return number


def integer(name: str, value: Any, low: int) -> int:
    """An integer option >= low, or a SolverOptionError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise SolverOptionError(f"option {name!r}: expected an integer, got {value!r}")
    if value < low:
        raise SolverOptionError(f"option {name!r}: must be >= {low}, got {value!r}")
    return int(value)


def choice(name: str, value: Any, choices: Sequence[str]) -> str:
    """One of the accepted words, or a SolverOptionError listing them."""
    if value not in choices:
        raise SolverOptionError(f"option {name!r}: {value!r} is not one of {', '.join(choices)}")
    return str(value)


def flag(name: str, value: Any) -> bool:
    """A boolean option (pomdp-solve's `true` / `false`)."""
    if not isinstance(value, (bool, np.bool_)):
        raise SolverOptionError(f"option {name!r}: expected True or False, got {value!r}")
    return bool(value)


def _terminal(name: str, value: Any) -> AlphaVectors | Path:
    """Terminal values: an AlphaVectors, an array of |S| values (one vector) or of
    (K, |S|) values (K vectors), or the path of an existing `.alpha` file."""
    if isinstance(value, AlphaVectors):
        return value
    if not isinstance(value, (str, os.PathLike)):
        try:
            vectors = np.array(value, dtype=float, ndmin=2)
        except (TypeError, ValueError):
            raise SolverOptionError(
                f"option {name!r}: expected an .alpha path, AlphaVectors or an array of "
                f"values, got {type(value).__name__}"
            ) from None
        if vectors.ndim != 2 or vectors.size == 0 or not np.isfinite(vectors).all():
            raise SolverOptionError(
                f"option {name!r}: expected |S| finite values or a (K, |S|) array of them, "
                f"got shape {np.shape(value)}"
            )
        return AlphaVectors(np.zeros(vectors.shape[0], dtype=int), vectors)
    path = Path(os.fspath(value))
    if not path.is_file():
        raise SolverOptionError(f"option {name!r}: no such file {path}")
    return path


def _beliefs(name: str, value: Any) -> np.ndarray:
    """Belief points (N, S): finite, non-negative, each summing to 1."""
    try:
        beliefs = np.array(value, dtype=float, ndmin=2)
    except (TypeError, ValueError):
        raise SolverOptionError(f"option {name!r}: expected an array of beliefs") from None
    if beliefs.ndim != 2 or beliefs.shape[0] == 0:
        raise SolverOptionError(
            f"option {name!r}: expected an (N, S) array of beliefs, got shape {beliefs.shape}"
        )
    if not np.isfinite(beliefs).all() or (beliefs < 0).any():
        raise SolverOptionError(f"option {name!r}: beliefs must be finite and non-negative")
    bad = np.flatnonzero(np.abs(beliefs.sum(axis=1) - 1.0) > 1e-9)
    if bad.size:
        raise SolverOptionError(
            f"option {name!r}: belief {int(bad[0])} sums to {beliefs[bad[0]].sum():.12g}, not 1"
        )
    beliefs.setflags(write=False)
    return beliefs


def _seed(name: str, value: Any) -> str:
    """-rand_seed: three non-negative integers, given as a triple or as "S1:S2:S3"."""
    parts = value.split(":") if isinstance(value, str) else value
    try:
        seeds = [int(p) for p in parts]
    except (TypeError, ValueError):
        seeds = []
    if len(seeds) != 3 or any(s < 0 for s in seeds):
        raise SolverOptionError(f"option {name!r}: expected three integers S1:S2:S3, got {value!r}")
    return ":".join(str(s) for s in seeds)


# option name -> its validator
_OPTIONS: dict[str, Callable[[str, Any], Any]] = {
    "discount": lambda n, v: _number(n, v, low=0.0, high=1.0),
    "epsilon": lambda n, v: _number(n, v, low=0.0),
    "stop_delta": lambda n, v: _number(n, v, low=0.0),
    "stop_criteria": lambda n, v: choice(n, v, STOP_CRITERIA),
    "time_limit": lambda n, v: _number(n, v, low=0.0, strict_low=True),
    "save_all": flag,
    "prune_epsilon": lambda n, v: _number(n, v, low=0.0),
    "lp_epsilon": lambda n, v: _number(n, v, low=0.0),
    "terminal_values": _terminal,
    "fg_type": lambda n, v: choice(n, v, FG_TYPES),
    "fg_points": lambda n, v: integer(n, v, 1),
    "fg_beliefs": _beliefs,
    "alg_rand": lambda n, v: integer(n, v, 0),
    "rand_seed": _seed,
    "mcgs_traj_length": lambda n, v: integer(n, v, 1),
    "mcgs_num_traj": lambda n, v: integer(n, v, 1),
    "mcgs_traj_iter_count": lambda n, v: integer(n, v, 1),
    "mcgs_prune_freq": lambda n, v: integer(n, v, 1),
    "memory_limit": lambda n, v: _number(n, v, low=0.0),
    "stat_summary": flag,
}
OPTION_NAMES = tuple(_OPTIONS)


def validate(name: str, value: Any) -> Any:
    """An option's value as it will be run, or a SolverOptionError (unknown name, bad value)."""
    if name not in _OPTIONS:
        raise SolverOptionError(
            f"unknown pomdp-solve option {name!r}; accepted: {', '.join(OPTION_NAMES)}"
        )
    return _OPTIONS[name](name, value)


def arguments(method: str, horizon: int | None, options: Mapping[str, Any]) -> list[str]:
    """The command line after the binary (files named as inside the run folder)."""
    args = ["-pomdp", MODEL_NAME, "-o", PREFIX, "-method", method]
    if horizon is not None:
        args += ["-horizon", str(horizon)]
    for name, value in options.items():
        if name == "terminal_values":
            args += ["-terminal_values", TERMINAL_NAME]
        elif name == "fg_beliefs":
            args += ["-fg_beliefs", BELIEFS_NAME]
        elif isinstance(value, bool):
            args += [f"-{name}", "true" if value else "false"]
        elif isinstance(value, float):
            args += [f"-{name}", _format_number(value)]
        else:
            args += [f"-{name}", str(value)]
    return args


def _format_number(value: float) -> str:
    """A number as pomdp-solve's option parser reads it (integers without a point)."""
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def format_beliefs(beliefs: np.ndarray) -> str:
    """The `-fg_beliefs` file: one belief per line, |S| numbers separated by spaces.

    Each distinct number is written once (`%.17g`, which reads back exactly) and the lines
    are put together from those texts: a few hundred beliefs of a few hundred states hold
    only a handful of distinct numbers.
    """
    values = np.ascontiguousarray(beliefs, dtype=float)
    if values.size == 0:
        return "\n" * len(values)
    # by bit pattern, so that -0.0 keeps its own text
    distinct, where = np.unique(values.view(np.int64), return_inverse=True)
    texts = np.array([f"{v:.17g}" for v in distinct.view(float)], dtype=object)
    rows = texts[where.reshape(values.shape)].tolist()
    return "".join(" ".join(row) + "\n" for row in rows)
