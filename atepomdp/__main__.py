"""`python -m atepomdp` runs the command-line tool."""

from __future__ import annotations

from atepomdp.cli import main

if __name__ == "__main__":
    main()
