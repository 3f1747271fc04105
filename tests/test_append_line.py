"""`_io.append_line`: a line added whole, through one rename, or the file left as it was."""

from __future__ import annotations

import pytest

from atepomdp import _io
from atepomdp.errors import OutputError


def test_lines_are_added_in_order_to_a_new_file(tmp_path):
    path = tmp_path / "lines.txt"
    _io.append_line(path, "one")
    _io.append_line(path, "two ünïcode")
    assert path.read_text(encoding="utf-8") == "one\ntwo ünïcode\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lines.txt"]  # no temporary left


def test_the_file_is_replaced_not_written_in_place(tmp_path):
    path = tmp_path / "lines.txt"
    _io.append_line(path, "one")
    before = path.stat().st_ino
    _io.append_line(path, "two")
    assert path.stat().st_ino != before  # a reader holding the old file saw it whole


def test_a_file_whose_last_line_is_cut_gains_nothing(tmp_path):
    path = tmp_path / "lines.txt"
    path.write_text("one\ntw")
    with pytest.raises(OutputError, match="its last line is not whole"):
        _io.append_line(path, "three")
    assert path.read_text() == "one\ntw"


def test_one_line_only(tmp_path):
    with pytest.raises(ValueError, match="one line"):
        _io.append_line(tmp_path / "lines.txt", "one\ntwo")


def test_a_missing_folder_is_an_output_error_naming_the_file(tmp_path):
    path = tmp_path / "missing" / "lines.txt"
    with pytest.raises(OutputError, match=r"lines\.txt"):
        _io.append_line(path, "one")
