"""Check the transcribed dissertation tables (atepomdp/data/dissertation_tables.csv) against
the dissertation's text: every value must be on the line its `source_line` names.

The text is not part of the project, so this is run by hand, not by the test suite:

    .venv/bin/python scripts/check_transcription.py PATH/TO/dissertation.txt

Exit 0 when every value is found, 1 (listing the rows) when some are not, 2 when the text
cannot be read.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from atepomdp.report.data import load_dissertation_tables


def _number(cell: str) -> float | None:
    """A table cell as a number, or None when it is not one."""
    try:
        return float(cell)
    except ValueError:
        return None


def missing_values(lines: list[str]) -> tuple[int, list[str]]:
    """How many transcribed values were looked up, and those that are not a cell of their
    source line (tab-separated)."""
    problems = []
    checked = 0
    for row in load_dissertation_tables().itertuples(index=False):
        if row.value != row.value:  # NaN: the text says N/A
            continue
        checked += 1
        number = int(row.source_line)
        if not 1 <= number <= len(lines):
            problems.append(f"{row.table} {row.metric} {row.statistic}: no line {number}")
            continue
        cells = [_number(c) for c in lines[number - 1].split("\t") if c.strip()]
        if row.value not in cells:
            problems.append(
                f"{row.table} {row.team}/{row.teammate} {row.metric} {row.statistic} = "
                f"{row.value}: not on line {number}"
            )
    return checked, problems


def main(argv: list[str] | None = None) -> int:
    """Read the text, compare, report."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("text", type=Path, help="the dissertation as plain text")
    args = parser.parse_args(argv)
    try:
        lines = args.text.read_text().splitlines()
    except OSError as exc:
        print(f"error: cannot read {args.text}: {exc.strerror}", file=sys.stderr)
        return 2
    checked, problems = missing_values(lines)
    for problem in problems:
        print(problem)
    print(f"{checked - len(problems)} of {checked} transcribed values found in {args.text}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
