"""The solver object: pomdp-solve's options as a value, `solve` the one verb that runs it.

`PomdpSolve(method="incprune", horizon=8).solve(model_or_path) -> Solution`, as in
POMDPs.jl. Every run happens in a fresh scratch folder (`process`), so nothing lands in
the caller's folder. The binary (`binary`) is the vendored build unless `binary=` or
`ATEPOMDP_POMDP_SOLVE` names another; the original pomdp-solve 5.x works too: it ignores
options it does not know and exits 0 on some failures, so success is judged by the
`.alpha` it leaves, and the one option it lacks (`-fg_beliefs`) is refused up front;
`-time_limit_output none` (ours too) is passed only to a binary whose -h lists it. The
options are checked and written by `options`, solutions kept by `cache`.
"""

from __future__ import annotations

import hashlib
import os
import re
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from atepomdp import _io
from atepomdp.errors import (
    AtepomdpError,
    EndlessSolveWarning,
    SolverError,
    SolverFileError,
    SolverOptionError,
    SolverTimeLimit,
)
from atepomdp.formats.alpha import format_alpha, parse_alpha
from atepomdp.formats.pg import parse_pg
from atepomdp.formats.pomdp_read import read_pomdp
from atepomdp.formats.pomdp_write import format_pomdp
from atepomdp.pomdp.model import SparsePOMDP, TabularPOMDP
from atepomdp.pomdp.policy import (
    AlphaVectorPolicy,
    AlphaVectors,
    PolicyGraph,
    PolicyGraphFile,
    PolicyTree,
)
from atepomdp.solver import options as opts
from atepomdp.solver.binary import (
    EVERY_RELEASE_METHODS,
    KNOWN_METHODS,
    find_binary,
    has_option,
    implemented_methods,
)
from atepomdp.solver.cache import SolutionCache
from atepomdp.solver.options import BELIEFS_NAME, MODEL_NAME, PREFIX, TERMINAL_NAME
from atepomdp.solver.process import EpochStat, SolverProcess, parse_epochs, scratch_folder

_TIME_LIMIT = re.compile(r"time limit", re.IGNORECASE)  # not the header's `time_limit = 0`
_CONVERGED = re.compile(r"\bconverged\b", re.IGNORECASE)
# the vendored binary's word for a set that is its own successor (its .pg is a graph)
_STOPPED_CHANGING = re.compile(r"stopped changing", re.IGNORECASE)


@dataclass
class Solution:
    """What `PomdpSolve.solve` returns: the policy, its controller and how the run went."""

    policy: AlphaVectorPolicy
    # the controller: a PolicyGraph when the final set is its own successor (or the run
    # converged), a PolicyTree when the run stopped at its horizon or time limit; None
    # when there is no `.pg` or the epochs' graphs were not kept (controller=False)
    graph: PolicyGraph | PolicyTree | None
    epochs: list[EpochStat]
    stdout: str
    stderr: str
    wall_time: float
    converged: bool  # the solver stopped by its own rule (not by horizon or time)
    time_limited: bool  # stopped by -time_limit (or by SIGINT at the deadline)
    options: dict[str, Any]  # method, horizon and every option given, as run
    binary: str
    files: dict[str, str] = field(default_factory=dict)  # "alpha" / "pg" -> the solver's text
    epoch_alphas: list[AlphaVectors] = field(default_factory=list)  # with save_all
    cached: bool = False
    cache_key: str | None = None  # its entry in the solution cache (None: solved without one)

    @property
    def alpha(self) -> AlphaVectors:
        """The value function as read from the `.alpha`."""
        return self.policy.to_alpha()

    @property
    def n_vectors(self) -> int:
        """The number of vectors of the final value function."""
        return len(self.policy)

    def write(self, prefix: str | os.PathLike[str], *, durable: bool = True) -> list[Path]:
        """Write PREFIX.alpha (and PREFIX.pg) with the solver's own text, atomically
        (``durable``: as for `atepomdp._io.write_bytes`)."""
        check_output_prefix(prefix)
        written = []
        for suffix in ("alpha", "pg"):
            if suffix in self.files:
                path = Path(f"{os.fspath(prefix)}.{suffix}")
                _io.write_text(path, self.files[suffix], durable=durable)
                written.append(path)
        return written


def check_output_prefix(prefix: str | os.PathLike[str]) -> Path:
    """The folder PREFIX.alpha goes into, or an AtepomdpError saying why it cannot: checked
    before a solve, so a long run never ends in a failed write."""
    folder = Path(prefix).expanduser().parent
    if not folder.exists():
        raise AtepomdpError(f"cannot write {prefix}.alpha: the folder {folder} does not exist")
    if not folder.is_dir():
        raise AtepomdpError(f"cannot write {prefix}.alpha: {folder} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise AtepomdpError(f"cannot write {prefix}.alpha: the folder {folder} is not writable")
    return folder


class PomdpSolve:
    """pomdp-solve's options as a value; `.solve(model_or_path)` runs it.

    Args:
        method: one of pomdp-solve's methods (`KNOWN_METHODS`); the binary must implement
            it (the vendored build: `METHODS`), which `solve` checks against its `-h`.
        horizon: epochs to run (None: until the stopping rule holds).
        binary: the pomdp-solve to run (see `find_binary`).
        cache: a `SolutionCache`, a folder, True for the default cache, or None.
        controller: keep what `Solution.graph` needs to be a correct controller. A run
            with a horizon writes each epoch's `.pg` (`-save_all true`), because when it
            stops at the horizon its final `.pg` names rows of the epoch before; False
            skips that (the graph is then None for such runs), for callers that use only
            the value function. A run without a horizon stopped by its time limit has no
            controller (None) for the same reason.
        **options: pomdp-solve's options by name: discount, epsilon, stop_delta,
            stop_criteria, time_limit, save_all, prune_epsilon, lp_epsilon,
            terminal_values (an .alpha path, AlphaVectors, or an array of |S| or (K, |S|)
            values), fg_type, fg_points, fg_beliefs (an (N, S) array seeding the grid; an
            extension of the vendored build).
    """

    def __init__(
        self,
        method: str = "incprune",
        horizon: int | None = None,
        binary: str | os.PathLike[str] | None = None,
        cache: SolutionCache | str | os.PathLike[str] | bool | None = None,
        controller: bool = True,
        **options: Any,
    ) -> None:
        self.method = opts.choice("method", method, KNOWN_METHODS)
        self.controller = opts.flag("controller", controller)
        self.horizon = None if horizon is None else opts.integer("horizon", horizon, 1)
        self.binary = binary
        unknown = sorted(set(options) - set(opts.OPTION_NAMES))
        if unknown:
            opts.validate(unknown[0], None)  # raises: names the option and the accepted ones
        self.options: dict[str, Any] = {
            name: opts.validate(name, value) for name, value in options.items() if value is not None
        }
        self.cache = _resolve_cache(cache)

    def __repr__(self) -> str:
        """The options as given (beliefs by shape)."""
        shown = {
            k: (f"<{v.shape[0]} beliefs>" if k == "fg_beliefs" else v)
            for k, v in self.options.items()
        }
        extra = "".join(f", {k}={v!r}" for k, v in shown.items())
        return f"PomdpSolve(method={self.method!r}, horizon={self.horizon!r}{extra})"

    @property
    def keeps_epochs(self) -> bool:
        """Whether runs write every epoch's files: asked for, or needed for the controller
        of a run that can stop at its horizon."""
        wants_tree = self.controller and self.horizon is not None
        return bool(self.options.get("save_all")) or wants_tree

    def _run_options(self) -> dict[str, Any]:
        """The options as passed to the binary: the given ones, and `save_all` when the
        controller needs every epoch's `.pg`."""
        options = dict(self.options)
        if self.keeps_epochs:
            options["save_all"] = True
        return options

    def arguments(self) -> list[str]:
        """The command line after the binary (files named as inside the run folder)."""
        return opts.arguments(self.method, self.horizon, self._run_options())

    def solve(
        self,
        model: TabularPOMDP | SparsePOMDP | str | os.PathLike[str],
        progress: Callable[[EpochStat], None] | None = None,
        keep_time_limited: bool = True,
    ) -> Solution:
        """Solve a TabularPOMDP, a SparsePOMDP or a `.POMDP` file (or fetch the solution
        from the cache).

        Args:
            model: the model, or the path of its `.POMDP` file.
            progress: called with each finished epoch's `EpochStat`; an exception it
                raises stops the run at once (nothing is read or cached) and propagates.
            keep_time_limited: False: a run stopped by its time limit raises
                `SolverTimeLimit` instead of reading its last finished epoch, which for a
                large exact set can be a gigabyte of text nobody will use; a binary that
                has `-time_limit_output` (ours) is told not to write it at all.

        Returns:
            The `Solution`: policy, controller, epochs and how the run went.
        """
        binary = find_binary(self.binary)
        self._check_method(binary)
        text, display, names, tabular = _model_input(model)
        if "fg_beliefs" in self.options:
            self._check_beliefs(binary, names["states"])
        self._check_terminal(names["states"])
        self._warn_if_endless(tabular)
        inputs = {MODEL_NAME: text}
        inputs.update(self._extra_inputs())
        key = None
        if self.cache is not None:
            key = self.cache.key(text, self._key_options(inputs), binary)
            entry = self.cache.get(key)
            if entry is not None:
                try:
                    solution = self._solution(
                        entry.files, entry.meta, names, str(binary), cached=True, display=display
                    )
                    solution.cache_key = key
                    return solution
                except (SolverError, SolverFileError, KeyError, TypeError, ValueError) as exc:
                    self.cache.warn_damaged(key, f"its solution cannot be used: {exc}")
        files, meta = self._run(binary, inputs, display, progress, keep_time_limited)
        solution = self._solution(files, meta, names, str(binary), cached=False, display=display)
        if key is not None and self.cache is not None and not solution.time_limited:
            self.cache.put(key, files, meta)
            solution.cache_key = key
        return solution

    def _check_method(self, binary: Path) -> None:
        """The method must be one the binary implements (as its -h lists them). Every
        pomdp-solve release runs `EVERY_RELEASE_METHODS`, so only the others are asked."""
        if self.method in EVERY_RELEASE_METHODS:
            return
        offered = implemented_methods(binary)
        if self.method not in offered:
            raise SolverOptionError(
                f"method {self.method!r} is not implemented by {binary} "
                f"(it implements {', '.join(offered)})"
            )

    def _check_terminal(self, states: list[str]) -> None:
        """Terminal vectors given as values must have one value per state."""
        terminal = self.options.get("terminal_values")
        if isinstance(terminal, AlphaVectors) and terminal.n_states != len(states):
            raise SolverOptionError(
                f"option 'terminal_values': vectors of {terminal.n_states} values for a "
                f"model of {len(states)} states"
            )

    def _warn_if_endless(self, model: TabularPOMDP | SparsePOMDP) -> None:
        """Discount 1 without a horizon stops only if the values stop changing exactly,
        which needs states that pay nothing and cannot be left; warn when there are none."""
        discount = self.options.get("discount", model.discount)
        if self.horizon is None and float(discount) >= 1.0 and not _has_zero_closed_set(model):
            warnings.warn(
                "discount 1 without a horizon, and no states that pay nothing and cannot be "
                "left: value iteration may never stop. Give a horizon or a time limit.",
                EndlessSolveWarning,
                stacklevel=3,
            )

    def _check_beliefs(self, binary: Path, states: list[str]) -> None:
        """fg_beliefs needs our binary (the original lacks it) and |S| numbers per belief."""
        beliefs = self.options["fg_beliefs"]
        if beliefs.shape[1] != len(states):
            raise SolverOptionError(
                f"option 'fg_beliefs': beliefs have {beliefs.shape[1]} "
                f"entries, the model has {len(states)} states"
            )
        if not has_option(binary, "fg_beliefs"):
            raise SolverOptionError(
                f"option 'fg_beliefs' is an atepomdp extension that {binary} does not have "
                "(the original pomdp-solve ignores it silently); use the vendored solver"
            )

    @staticmethod
    def _discard_time_limited(binary: Path) -> list[str]:
        """`-time_limit_output none` when the binary lists it in its -h (ours does, the
        original lacks it): a time-limited run then writes no files nobody will read."""
        if has_option(binary, "time_limit_output"):
            return ["-time_limit_output", "none"]
        return []

    def _extra_inputs(self) -> dict[str, str]:
        """The auxiliary input files of the options, by their run-folder names."""
        extra: dict[str, str] = {}
        terminal = self.options.get("terminal_values")
        if isinstance(terminal, AlphaVectors):
            extra[TERMINAL_NAME] = format_alpha(terminal)
        elif terminal is not None:
            extra[TERMINAL_NAME] = Path(terminal).read_text()
        if "fg_beliefs" in self.options:
            extra[BELIEFS_NAME] = opts.format_beliefs(self.options["fg_beliefs"])
        return extra

    def _key_options(self, inputs: Mapping[str, str]) -> dict[str, Any]:
        """The cache key's view of the options: values as run, input files by content hash.

        The time limit is left out: only runs that finished within it are stored, and those
        are the same whatever the limit was.
        """
        key: dict[str, Any] = {"method": self.method, "horizon": self.horizon}
        for name, value in self._run_options().items():
            if name == "time_limit":
                continue
            if name == "terminal_values":
                value = _sha256(inputs[TERMINAL_NAME])
            elif name == "fg_beliefs":
                value = _sha256(inputs[BELIEFS_NAME])
            key[name] = value
        return key

    def _run(
        self,
        binary: Path,
        inputs: Mapping[str, str],
        display: str,
        progress: Callable[[EpochStat], None] | None,
        keep_time_limited: bool = True,
    ) -> tuple[dict[str, str], dict[str, Any]]:
        """Run the binary in a temporary folder; the output files' text and the run's facts
        (`SolverTimeLimit` for a time-limited run the caller does not keep)."""
        args = self.arguments()
        if not keep_time_limited and "time_limit" in self.options:
            args += self._discard_time_limited(binary)
        with scratch_folder(inputs) as work:
            run = SolverProcess(binary, args, work, progress, self.options.get("time_limit"))
            run.wait()
            stdout, stderr = "".join(run.lines), run.stderr()
            facts = {
                "stdout": stdout,
                "stderr": stderr,
                "wall_time": run.wall_time,
                "returncode": run.returncode,
                "interrupted": run.interrupted,
            }
            if run.killed:
                raise SolverError(
                    f"pomdp-solve did not stop within {run.deadline:.0f} s of its "
                    f"{self.options['time_limit']} s time limit and was killed",
                    returncode=run.returncode,
                    stdout=stdout,
                    stderr=stderr,
                )
            limited = run.interrupted or any(_TIME_LIMIT.search(line) for line in run.lines)
            limited = limited and "time_limit" in self.options
            if limited and run.returncode == 0 and not keep_time_limited:
                raise SolverTimeLimit(
                    f"pomdp-solve stopped at its {self.options.get('time_limit'):g} s time limit "
                    f"after {run.wall_time:.1f} s; its last finished epoch was not read",
                    wall_time=run.wall_time,
                    stdout=stdout,
                    stderr=stderr,
                )
            alpha_path = work / f"{PREFIX}.alpha"
            if run.returncode != 0 or not alpha_path.is_file():
                raise SolverError(
                    _failure_message(
                        run.returncode, stdout, stderr, display, alpha_path.is_file(), work
                    ),
                    returncode=run.returncode,
                    stdout=stdout,
                    stderr=stderr,
                )
            files = {"alpha": alpha_path.read_text()}
            pg_path = work / f"{PREFIX}.pg"
            if pg_path.is_file():
                files["pg"] = pg_path.read_text()
            kinds = ("alpha", "pg") if self.options.get("save_all") else ("pg",)
            if self.keeps_epochs and not _STOPPED_CHANGING.search(stdout):
                for kind in kinds:
                    for path in sorted(work.glob(f"{PREFIX}.{kind}*"), key=lambda p: p.name):
                        suffix = path.name[len(f"{PREFIX}.{kind}") :]
                        if suffix.isdigit():
                            files[f"{kind}{suffix}"] = path.read_text()
            elif self.options.get("save_all"):
                for path in sorted(work.glob(f"{PREFIX}.alpha*"), key=lambda p: p.name):
                    suffix = path.name[len(f"{PREFIX}.alpha") :]
                    if suffix.isdigit():
                        files[f"alpha{suffix}"] = path.read_text()
            return files, facts

    def _solution(
        self,
        files: Mapping[str, str],
        facts: Mapping[str, Any],
        names: Mapping[str, list[str]],
        binary: str,
        cached: bool,
        display: str = "<model>",
    ) -> Solution:
        """Build a Solution from the solver's output files and the run's facts; a file that
        does not read is named by what it is (`display`: the model), not by its name in
        the run's scratch folder."""
        parsed: dict[str, Any] = {}
        for name, text in files.items():
            reader = parse_pg if name.startswith("pg") else parse_alpha
            origin = "the cached" if cached else "pomdp-solve's"
            parsed[name] = reader(text, source=f"{origin} .{name} of {display}")
        alpha: AlphaVectors = parsed["alpha"]
        if alpha.n_states != len(names["states"]):
            raise SolverError(
                f"pomdp-solve wrote vectors of {alpha.n_states} values for a "
                f"model of {len(names['states'])} states"
            )
        policy = AlphaVectorPolicy.from_alpha(alpha, names["actions"])
        stdout = str(facts["stdout"])
        lines = stdout.splitlines()
        epochs = parse_epochs(lines)
        time_limited = bool(facts.get("interrupted")) or any(
            _TIME_LIMIT.search(line) for line in lines
        )
        last = epochs[-1].epoch if epochs else 0
        converged = not time_limited and (
            any(_CONVERGED.search(line) for line in lines)
            or self.horizon is None
            or last < self.horizon
        )
        graph = _controller(parsed, alpha, names, stdout, converged, last)
        per_epoch = sorted(
            int(k[len("alpha") :])
            for k in parsed
            if k.startswith("alpha") and k[len("alpha") :].isdigit()
        )
        history = [parsed[f"alpha{epoch}"] for epoch in per_epoch]
        options = {
            "method": self.method,
            "horizon": self.horizon,
            **{
                k: (
                    v.tolist()
                    if isinstance(v, np.ndarray)
                    else str(v)
                    if isinstance(v, Path)
                    else v
                )
                for k, v in self.options.items()
            },
        }
        return Solution(
            policy=policy,
            graph=graph,
            epochs=epochs,
            stdout=stdout,
            stderr=str(facts["stderr"]),
            wall_time=float(facts["wall_time"]),
            converged=converged,
            time_limited=time_limited,
            options=options,
            binary=binary,
            files={k: files[k] for k in ("alpha", "pg") if k in files},
            epoch_alphas=history,
            cached=cached,
        )


def _controller(
    parsed: Mapping[str, Any],
    alpha: AlphaVectors,
    names: Mapping[str, list[str]],
    stdout: str,
    converged: bool,
    last: int,
) -> PolicyGraph | PolicyTree | None:
    """The run's controller: a graph when its final set is its own successor (or the run
    converged, as pomdp-solve's users read it), else the tree of every epoch's `.pg`;
    None when there is no `.pg`, or when the epochs' graphs that a tree needs were not
    kept."""
    pg: PolicyGraphFile | None = parsed.get("pg")
    if pg is None:
        return None
    actions, observations = names["actions"], names["observations"]
    if _STOPPED_CHANGING.search(stdout) or converged:
        return PolicyGraph(pg, alpha, actions, observations)
    layers: list[PolicyGraphFile] = [
        parsed[f"pg{epoch}"] for epoch in range(1, last + 1) if f"pg{epoch}" in parsed
    ]
    if last == 0 or len(layers) != last:
        return None
    return PolicyTree(layers, alpha, actions, observations)


def _public_names(text: str, display: str, work: Path | None) -> str:
    """The solver's words with the run folder's internal names replaced by what they
    stand for: the model's own name, "the .alpha output", "the terminal values"."""
    if work is not None:
        text = text.replace(f"{work}{os.sep}", "").replace(str(work), "the run folder")
    text = re.sub(
        rf"(?<![\w.]){re.escape(PREFIX)}\.(alpha|pg)(?:\.tmp\w*|\d+)?", r"the .\1 output", text
    )
    text = re.sub(rf"(?<![\w.]){re.escape(TERMINAL_NAME)}\b", "the terminal values", text)
    text = re.sub(rf"(?<![\w.]){re.escape(BELIEFS_NAME)}\b", "the grid's belief points", text)
    return re.sub(rf"(?<![\w.]){re.escape(MODEL_NAME)}\b", lambda _: display, text)


def _failure_message(
    returncode: int | None,
    stdout: str,
    stderr: str,
    display: str,
    wrote_alpha: bool,
    work: Path | None = None,
) -> str:
    """One message from a failed run: the solver's own error lines, with our file name."""
    said = [line.strip() for line in stderr.splitlines() if line.strip()]
    said += [
        line.strip()
        for line in stdout.splitlines()
        if re.search(r"error|abort|cannot|could not|invalid", line, re.IGNORECASE)
    ]
    if not said:
        said = [line.strip() for line in stdout.splitlines() if line.strip()][-3:]
    text = _public_names("\n".join(dict.fromkeys(said)), display, work)
    if returncode is not None and returncode < 0:
        what = f"pomdp-solve was killed by signal {-returncode}"
    elif returncode:
        what = f"pomdp-solve failed (exit {returncode})"
    else:
        what = (
            "pomdp-solve exited 0 but wrote no .alpha" if not wrote_alpha else "pomdp-solve failed"
        )
    return f"{what}: {text}" if text else what


def _has_zero_closed_set(model: TabularPOMDP | SparsePOMDP) -> bool:
    """Whether some non-empty set of states pays nothing under every action and is never
    left (an absorbing end), found as the largest such set by peeling states off."""
    kept = np.all(model.R == 0.0, axis=0)
    while kept.any():
        leaves: np.ndarray
        if isinstance(model, SparsePOMDP):
            leaves = np.zeros(int(kept.sum()), dtype=bool)
            for T_a in model.T:
                leaves |= np.diff(T_a[kept][:, ~kept].indptr) > 0
        else:
            leaves = np.asarray((model.T[:, kept][:, :, ~kept] > 0).any(axis=(0, 2)))
        if not leaves.any():
            return True
        kept[np.flatnonzero(kept)[leaves]] = False
    return False


def _model_input(
    model: TabularPOMDP | SparsePOMDP | str | os.PathLike[str],
) -> tuple[str, str, dict[str, list[str]], TabularPOMDP | SparsePOMDP]:
    """The `.POMDP` text to solve, the name to show in messages, the model's names and the
    model itself."""
    if isinstance(model, (str, os.PathLike)):
        path = Path(model)
        if not path.is_file():
            raise SolverError(f"{path}: no such .POMDP file")
        tabular: TabularPOMDP | SparsePOMDP = read_pomdp(path, sparse=True)  # at any size
        # bytes that are not UTF-8 can only be in comments of a file the reader accepts:
        # replaced, the solver reads the same model
        text = path.read_bytes().decode("utf-8", errors="replace")
        display = str(path)
    else:
        tabular = model
        text = format_pomdp(tabular)  # validates first
        display = "<model>"
    names = {
        "states": list(tabular.states),
        "actions": list(tabular.actions),
        "observations": list(tabular.observations),
    }
    return text, display, names, tabular


def _sha256(text: str) -> str:
    """The hex sha256 of a text (its UTF-8 bytes)."""
    return hashlib.sha256(text.encode()).hexdigest()


def _resolve_cache(
    cache: SolutionCache | str | os.PathLike[str] | bool | None,
) -> SolutionCache | None:
    """The cache argument as a SolutionCache (True: the default folder) or None."""
    if cache is None or cache is False:
        return None
    if isinstance(cache, SolutionCache):
        return cache
    if cache is True:
        return SolutionCache()
    return SolutionCache(cache)
