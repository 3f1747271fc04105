"""A failed solve speaks of the user's files, never of the run's scratch folder or the
solver's temporary names (which no longer exist when the message is read)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from helpers import problem

from atepomdp.errors import SolverError
from atepomdp.solver.pomdpsolve import PomdpSolve

FAILING = """#!{python}
import os, sys
if sys.argv[1:] == ["-h"]:
    sys.exit(print("Usage: pomdp-solve -pomdp FILE"))
here = os.getcwd()
print(f"m.POMDP:3:1: something odd", file=sys.stderr)
print(f"could not write {{here}}/out.alpha.tmpQ1w2E3: No space left on device", file=sys.stderr)
print(f"while reading {{here}}/t.alpha and out.pg7", file=sys.stderr)
sys.exit(1)
"""


def test_a_failure_names_the_model_not_the_scratch_folder(tmp_path: Path) -> None:
    binary = tmp_path / "pomdp-solve"
    binary.write_text(FAILING.format(python=sys.executable))
    binary.chmod(0o755)
    with pytest.raises(SolverError) as failed:
        PomdpSolve(binary=binary).solve(problem("tiger"))
    message = str(failed.value)
    assert f"{problem('tiger')}:3:1: something odd" in message
    assert "could not write the .alpha output: No space left on device" in message
    assert "the terminal values" in message and "the .pg output" in message
    for internal in ("atepomdp-solve-", "out.alpha", "tmpQ1w2E3", "m.POMDP", "t.alpha"):
        assert internal not in message, message
