"""Dissertation Appendix B on the Two-Starts layout: one start-agnostic ATE-POMDP against
one model per start over all 8 (start, task) intentions; prints a Markdown table.

A thin wrapper of `atepomdp.experiment.appendix_b` (the same table is in report.md's
"Appendix B" section of `make reproduce`).

    .venv/bin/python scripts/appendix_b.py [--method grid|incprune] [--time-limit S]
"""

from __future__ import annotations

import argparse

from atepomdp.errors import AtepomdpError
from atepomdp.experiment.appendix_b import appendix_b


def main() -> None:
    """Measure every intention; print the table and the explanation."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--method", choices=["grid", "incprune"], default="grid")
    parser.add_argument("--time-limit", type=float, default=60.0, help="incprune's limit (s)")
    args = parser.parse_args()
    try:
        result = appendix_b(args.method, args.time_limit)
    except AtepomdpError as exc:
        raise SystemExit(f"error: {exc}") from None
    print("## Appendix B: Two-Starts, one start-agnostic model versus one model per start\n")
    print("\n".join(result.markdown()))
    print()
    print(result.explanation())


if __name__ == "__main__":
    main()
