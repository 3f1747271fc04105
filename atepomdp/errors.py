"""Every error the package raises, one class each, under one root.

`AtepomdpError` is a failure caused by the input or the environment: the command line
prints it as one message without a traceback and exits 1. `LocatedError` adds the place
in a file, printed as ``FILE:LINE:COL: message``.
"""

from __future__ import annotations

import numpy as np


class AtepomdpError(Exception):
    """A failure caused by input or environment, reported to the user as one message."""


class LocatedError(AtepomdpError):
    """An error at a place in a file: ``FILE:LINE:COL: message`` (line and column 1-based)."""

    def __init__(
        self,
        message: str,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        super().__init__(str(self))

    def __str__(self) -> str:
        where = [str(p) for p in (self.file, self.line, self.column) if p is not None]
        return f"{':'.join(where)}: {self.message}" if where else self.message


class MoveError(AtepomdpError):
    """A word that names none of the person's five moves."""


class LayoutError(LocatedError):
    """A layout that cannot be read: bad file, bad grid, bad trajectory, unknown name."""


class BehaviourError(AtepomdpError):
    """Learning gave no usable behaviour, or a behaviour was asked for that is none."""


class ModelError(AtepomdpError):
    """A tabular model that is not a proper POMDP (bad shape, row, name or start belief)."""


class PomdpSyntaxError(LocatedError):
    """A ``.POMDP`` file the grammar or the probability rules reject, located in the file."""


class SolverFileError(LocatedError):
    """A malformed ``.alpha`` or ``.pg`` text, located by line and column."""


class PomdpxError(LocatedError):
    """A POMDPX file that is not well-formed, breaks the schema's structure, or describes
    a model this reader does not hold (located by line and column)."""


class FormatError(AtepomdpError):
    """A file whose suffix names no model format this package reads or writes."""


class PolicyError(AtepomdpError):
    """A question a policy cannot answer: a belief of the wrong size, an impossible
    observation at a controller node, an action index without a name."""


class BeliefError(AtepomdpError):
    """A belief that cannot be made: no state fits the request, an unknown name, or a
    belief-space sample asked for with an unknown method or a bad count."""


class ImpossibleObservation(AtepomdpError):
    """An observation that cannot follow the belief and action: the model does not fit."""

    def __init__(self, action: str, observation: str, belief: np.ndarray) -> None:
        self.action = action
        self.observation = observation
        self.belief = np.array(belief, dtype=float)
        super().__init__(
            f"observation {observation!r} has probability 0 after action {action!r} at this belief"
        )


class StepthroughError(AtepomdpError):
    """A step-through asked for what the model cannot give (bad start state or belief)."""


class SolverError(AtepomdpError):
    """pomdp-solve is missing, refused its input, or failed; carries what it said."""

    def __init__(
        self, message: str, *, returncode: int | None = None, stdout: str = "", stderr: str = ""
    ) -> None:
        self.returncode = returncode
        self.stdout = stdout
        self.stderr = stderr
        super().__init__(message)


class SolverOptionError(SolverError):
    """An option pomdp-solve would not accept (unknown name, bad value)."""


class SolverTimeLimit(SolverError):
    """The run stopped at its time limit and the caller did not want the partial result
    (``solve(..., keep_time_limited=False)``): its files were not read. ``wall_time``: how
    long the run took."""

    def __init__(
        self, message: str, *, wall_time: float, stdout: str = "", stderr: str = ""
    ) -> None:
        self.wall_time = wall_time
        super().__init__(message, returncode=0, stdout=stdout, stderr=stderr)


class SolveStopped(SolverError):
    """A progress callback stopped the run before it finished (the planner's forecast that
    an exact solve would overrun its budget); nothing of the run is read or cached."""


class EndlessSolveWarning(UserWarning):
    """A solve that may never stop (discount 1 and no horizon)."""


class EvaluationError(AtepomdpError):
    """A policy evaluation that cannot be done as asked (no horizon for an endless model,
    a horizon beyond a policy tree's, a controller that is not closed, ...)."""


class InteropError(AtepomdpError):
    """A model another library holds that cannot be carried over, or a missing library."""


class AteError(AtepomdpError):
    """An ATE-POMDP that cannot be built or asked (unknown variant, task or perspective)."""


class SimulationError(AtepomdpError):
    """A simulation that cannot run as asked (unknown team, S with arranged order, ...)."""


class PlayError(AtepomdpError):
    """A play session that cannot run or go on as asked (a busy port, a move not allowed)."""


class RecordError(LocatedError):
    """A line of a play recording that is not a whole episode record (FILE:LINE)."""


class ObservedBehavioursError(LocatedError):
    """A behaviours file of observed paths that does not hold what `learn` writes."""


class ExperimentError(AtepomdpError):
    """An experiment that could not run, or whose result is not what the report needs."""


class RenderError(AtepomdpError):
    """A picture that cannot be made or written (a gridworld, a solution's drawing)."""


class Terminated(KeyboardInterrupt):
    """The program was asked to end by a signal (SIGTERM, SIGHUP): it unwinds like Ctrl-C,
    cleaning up as it goes, and exits with 128 + the signal's number."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(f"ended by signal {signum}")


class CacheWarning(UserWarning):
    """The solution cache could not be used as asked: a damaged entry (solved again) or a
    folder that cannot be written (the result is kept without it)."""


class OutputError(AtepomdpError, OSError):
    """An output file that cannot be written (a full disk, a read-only folder, a folder
    in the way): names the file, never the temporary it was written through."""

    def __init__(self, path: object, reason: str, errno: int | None = None) -> None:
        self.path = str(path)
        self.reason = reason
        OSError.__init__(self, errno, reason)

    def __str__(self) -> str:
        return f"cannot write {self.path}: {self.reason}"


class ResumeWarning(UserWarning):
    """A stored result or model file of an earlier run that does not check: it is made
    again instead of being resumed."""
