"""Gridworld layouts: the registry of the shipped ones, and loading a user's file.

The shipped layouts live in `data/`, one file each (the format is described in
`parser`): the six of the dissertation's chapter 4 (`CHAPTER_4`, in its order), then
Appendix B's Two-Starts. `names()` lists them, `load(x)` takes a shipped layout's name or
a path to a user's file; a shipped name wins over a file of the same name in the current
folder (write `./sample` for the file). Errors are `LayoutError`s located by file, line
and column.
"""

from __future__ import annotations

from importlib import resources
from importlib.abc import Traversable
from pathlib import Path

from atepomdp.errors import LayoutError
from atepomdp.layouts.parser import EMPTY, START, Layout, parse

#: the layouts of the dissertation's chapter 4 experiments, in its order
CHAPTER_4: tuple[str, ...] = ("sample", "5x5a", "5x5b", "5x5c", "6x6", "7x7")
#: the layout of its Appendix B (two start cells)
APPENDIX_B: tuple[str, ...] = ("two-starts",)
_ORDER = CHAPTER_4 + APPENDIX_B  # any other shipped file comes after, by name

__all__ = [
    "APPENDIX_B",
    "CHAPTER_4",
    "EMPTY",
    "START",
    "Layout",
    "LayoutError",
    "file_of",
    "load",
    "names",
    "parse",
]


def _data() -> Traversable:
    """The folder of the shipped layout files."""
    return resources.files(__name__).joinpath("data")


def names() -> list[str]:
    """The names of the layouts shipped with the package, the dissertation's first."""
    found = [
        entry.name[: -len(".txt")] for entry in _data().iterdir() if entry.name.endswith(".txt")
    ]
    rank = {name: i for i, name in enumerate(_ORDER)}
    return sorted(found, key=lambda n: (rank.get(n, len(rank)), n))


def file_of(name: str) -> Traversable:
    """The file of a shipped layout (to copy and edit)."""
    return _data().joinpath(f"{name}.txt")


def load(name_or_path: str | Path) -> Layout:
    """A shipped layout by name (`"sample"`), or a user's layout file by path.

    Args:
        name_or_path: a name from `names()`, or the path of a layout file.

    Returns:
        The parsed layout (its `source` is the name, or the file's path).
    """
    text_name = str(name_or_path)
    if isinstance(name_or_path, str) and text_name in names():
        return parse(file_of(text_name).read_text(encoding="utf-8"), source=text_name)
    path = Path(name_or_path)
    if path.is_file():
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise LayoutError(f"cannot read layout file: {exc}", file=str(path)) from None
        return parse(text, source=str(path))
    if path.exists():
        raise LayoutError("not a layout file", file=str(path))
    known = ", ".join(names())
    raise LayoutError(f"unknown layout {text_name!r}: not a shipped layout ({known}) nor a file")
