"""Write the example problems of `atepomdp.pomdp.examples` as `.POMDP` files.

The test suite keeps them in `tests/data/problems` and checks that they are exactly what
this writes; run it again after changing an example:

    .venv/bin/python scripts/write_examples.py tests/data/problems
"""

from __future__ import annotations

import argparse
from pathlib import Path

from atepomdp.formats.pomdp_write import write_pomdp
from atepomdp.pomdp.examples import EXAMPLES


def main() -> None:
    """Write every example to DIR/NAME.POMDP (atomically) and print the paths."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path, help="the folder to write into (created)")
    folder = parser.parse_args().folder
    folder.mkdir(parents=True, exist_ok=True)
    for name, build in EXAMPLES.items():
        path = folder / f"{name}.POMDP"
        write_pomdp(build(), path)
        print(path)


if __name__ == "__main__":
    main()
