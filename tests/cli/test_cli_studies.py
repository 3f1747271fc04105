"""`atepomdp random-layout` and `atepomdp studies`: files, resuming, and clear refusals."""

from __future__ import annotations

from pathlib import Path

import pytest

from atepomdp.cli import main
from atepomdp.layouts import load


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Run `atepomdp ARGV`; its exit status, stdout and stderr."""
    with pytest.raises(SystemExit) as done:
        main(argv)
    out, err = capsys.readouterr()
    return int(done.value.code or 0), out, err


def test_random_layout_same_seed_same_bytes(tmp_path: Path, capsys):
    args = ["random-layout", "--size", "6x8", "--objects", "5", "--starts", "2", "--seed", "4"]
    code, out, _ = run([*args, "--out", str(tmp_path / "a.txt")], capsys)
    assert code == 0 and "random-6x8-k5-s2-seed4, 6x8, 5 objects, 2 start cell(s)" in out
    run([*args, "--out", str(tmp_path / "b.txt")], capsys)
    run([*args[:-1], "5", "--out", str(tmp_path / "c.txt")], capsys)
    a, b, c = ((tmp_path / f"{n}.txt").read_bytes() for n in "abc")
    assert a == b and a != c
    layout = load(tmp_path / "a.txt")
    assert (layout.n_rows, layout.n_cols, len(layout.objects), len(layout.starts)) == (6, 8, 5, 2)


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["--size", "6", "--objects", "3"], 2, "expected ROWSxCOLUMNS"),
        (["--size", "2x2", "--objects", "4"], 1, "do not fit on a 2x2 grid"),
        (["--size", "5x5", "--objects", "0"], 2, "--objects"),
    ],
)
def test_random_layout_refusals(tmp_path: Path, capsys, args, code, message):
    got, _, err = run(["random-layout", *args, "--seed", "1", "--out", str(tmp_path / "x")], capsys)
    assert got == code and message in err and "Traceback" not in err
    assert not (tmp_path / "x").exists()


def test_random_layout_missing_folder(tmp_path: Path, capsys):
    target = tmp_path / "nowhere" / "x.txt"
    code, _, err = run(
        ["random-layout", "--size", "5x5", "--objects", "3", "--seed", "1", "--out", str(target)],
        capsys,
    )
    assert code == 1 and "does not exist" in err


STUDY = [
    "studies",
    "--random-layouts",
    "2",
    "--episodes",
    "1",
    "--jobs",
    "1",
    "--no-scaling",
    "--no-robustness",
    "--no-people-study",
]


def test_studies_writes_a_report_and_resumes(tmp_path: Path, capsys):
    code, out, err = run([*STUDY, "--out", str(tmp_path)], capsys)
    assert code == 0, err
    assert "generalisation: 2 tasks ran, 0 resumed" in out
    assert "generalisation: 2 tasks on this process" in err
    assert (tmp_path / "generalisation.parquet").is_file()
    report = (tmp_path / "report.md").read_text()
    assert "2 random layouts" in report and "## Chapter 4's teams on random layouts" in report
    code, out, _ = run([*STUDY, "--out", str(tmp_path)], capsys)
    assert code == 0 and "generalisation: 0 tasks ran, 2 resumed" in out
    code, _, err = run([*STUDY[:4], "2", *STUDY[5:], "--out", str(tmp_path)], capsys)
    assert code == 1 and "other parameters" in err and "Traceback" not in err


def test_studies_usage_errors(tmp_path: Path, capsys):
    code, _, err = run(
        ["studies", "--out", str(tmp_path), "--jobs", "2", "--scheduler", "local"], capsys
    )
    assert code == 2 and "not both" in err
    code, _, err = run(["studies", "--out", str(tmp_path), "--scheduler", "udp://x:1"], capsys)
    assert code == 2 and "expected local" in err
