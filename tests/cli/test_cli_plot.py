"""`atepomdp plot`: each picture is written (PNG, SVG, dot source), and a solution without
a closed policy graph is refused."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from helpers import run_cli

from atepomdp.formats.pomdp_write import write_pomdp
from atepomdp.pomdp.examples import tiger

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def solved(tmp_path_factory, solver_binary) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("plot")
    model = folder / "tiger.POMDP"
    write_pomdp(tiger(), model)
    code, _, err = run_cli(["-q", "solve", str(model), "--out", str(folder / "sol")])
    assert code == 0, err
    return model, folder / "sol"


def test_policy_graph_png_svg_and_dot(solved, tmp_path):
    model, prefix = solved
    png, svg, dot = tmp_path / "g.png", tmp_path / "g.svg", tmp_path / "g.dot"
    for target, extra in ((png, ["--layout", "matplotlib"]), (svg, []), (dot, [])):
        argv = ["plot", "policy-graph", str(model), "--solution", str(prefix), "--out", str(target)]
        code, out, err = run_cli([*argv, *extra])
        assert code == 0, err
        assert out.strip() == f"wrote {target}"
    assert png.read_bytes().startswith(PNG_MAGIC) and png.stat().st_size > 10_000
    assert "<svg" in svg.read_text()
    assert re.search(r"start -> n\d+;", dot.read_text())


def test_value_function_and_belief_space(solved, tmp_path):
    model, prefix = solved
    value = tmp_path / "v.png"
    code, _, err = run_cli(
        ["plot", "value-function", str(model), "--solution", str(prefix), "--out", str(value)]
    )
    assert code == 0, err
    assert value.read_bytes().startswith(PNG_MAGIC)
    space = tmp_path / "b.png"
    code, _, err = run_cli(
        [
            "plot",
            "belief-space",
            str(model),
            "--solution",
            str(prefix),
            "--out",
            str(space),
            "-n",
            "50",
            "--method",
            "trajectories",
            "--trajectories",
            "2",
            "--horizon",
            "5",
        ]
    )
    assert code == 0, err
    assert space.stat().st_size > 10_000


def test_pictures_of_nothing_are_refused(solved, tmp_path):
    model, prefix = solved
    code, _, err = run_cli(
        [
            "plot",
            "value-function",
            str(model),
            "--solution",
            str(prefix),
            "--out",
            str(tmp_path / "v.gif"),
        ]
    )
    assert code == 1 and "Error:" in err and ".png" in err
    (tmp_path / "lone.alpha").write_text(Path(f"{prefix}.alpha").read_text())
    code, _, err = run_cli(
        [
            "plot",
            "policy-graph",
            str(model),
            "--solution",
            str(tmp_path / "lone"),
            "--out",
            str(tmp_path / "g.png"),
        ]
    )
    assert code == 2 and "lone.pg does not exist" in err
