"""`atepomdp build`: the files it writes, their sizes, the manifest, and its exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from helpers import run_cli

from atepomdp import layouts
from atepomdp.formats import read_pomdp


def test_sample_dynamic_writes_five_models_and_a_manifest(tmp_path: Path) -> None:
    """Five files with 25, 23, 23, 23, 23 states; the manifest names each one."""
    rc, out, err = run_cli(["build", "sample", "--variant", "D", "--out", str(tmp_path)])
    assert rc == 0, err
    files = sorted(tmp_path.glob("*.POMDP"))
    assert len(files) == 5
    sizes = {read_pomdp(f).n_states for f in files}
    assert sorted(read_pomdp(tmp_path / f"sample-D-{p}.POMDP").n_states for p in "HABCD") == [
        23,
        23,
        23,
        23,
        25,
    ]
    assert sizes == {23, 25}
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["layout"] == "sample" and manifest["variant"] == "D"
    entries = {m["perspective"]: m for m in manifest["models"]}
    assert list(entries) == ["H", "A", "B", "C", "D"]
    for perspective, entry in entries.items():
        model = read_pomdp(tmp_path / entry["file"])
        assert [s["name"] for s in entry["states"]] == model.states
        assert len(entry["trajectories"]) == (4 if perspective == "H" else 3)
        assert all(t["moves"][-1] == "collect" for t in entry["trajectories"])
    assert "sample-D-H.POMDP: 25 states" in out


def test_static_models_have_assisting_actions(tmp_path: Path) -> None:
    """--variant S: assist_X actions, every task of the perspective."""
    rc, _, err = run_cli(["build", "sample", "--variant", "S", "--out", str(tmp_path)])
    assert rc == 0, err
    model = read_pomdp(tmp_path / "sample-S-H.POMDP")
    assert model.actions == ["wait", "assist_A", "assist_B", "assist_C", "assist_D"]
    assert len(list(tmp_path.glob("*.POMDP"))) == 5


@pytest.mark.parametrize("name", layouts.names())
def test_every_layout_builds(name: str, tmp_path: Path) -> None:
    """One file per perspective, for each layout (two-starts has H1 and H2)."""
    rc, _, err = run_cli(["-q", "build", name, "--out", str(tmp_path)])
    assert rc == 0, err
    expected = {f"{name}-D-{p}.POMDP" for p in layouts.load(name).perspectives()}
    assert {f.name for f in tmp_path.glob("*.POMDP")} == expected


def test_a_layout_file_path_works(tmp_path: Path) -> None:
    """LAYOUT may be a path to a layout file."""
    source = tmp_path / "mine.txt"
    source.write_text("A.H\n...\n..B\n")
    rc, _, err = run_cli(["build", str(source), "--out", str(tmp_path / "out")])
    assert rc == 0, err
    assert len(list((tmp_path / "out").glob("*.POMDP"))) == 3


@pytest.mark.parametrize(
    ("args", "code", "words"),
    [
        (["build", "nowhere", "--out", "x"], 2, "neither a layout file nor a shipped layout"),
        (["build", "sample"], 2, "--out"),
        (["build", "sample", "--variant", "X", "--out", "x"], 2, "'X' is not one of"),
    ],
)
def test_usage_errors_exit_2(args: list[str], code: int, words: str) -> None:
    """Mistakes on the command line: exit 2, a message, no traceback."""
    rc, _, err = run_cli(args)
    assert rc == code and words in err and "Traceback" not in err


def test_runtime_failure_exits_1(tmp_path: Path) -> None:
    """An output folder that cannot be made (inside a file): exit 1 with a message; a
    file given as the folder is a usage error."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    rc, _, err = run_cli(["build", "sample", "--out", str(blocker / "sub")])
    assert rc == 1 and "cannot create" in err and "Traceback" not in err
    rc, _, err = run_cli(["build", "sample", "--out", str(blocker)])
    assert rc == 2 and "Traceback" not in err


def test_help() -> None:
    """--help works and names the options."""
    rc, out, _ = run_cli(["build", "--help"])
    assert rc == 0 and "--variant" in out and "--out" in out


def test_full_writes_the_one_full_model(tmp_path: Path) -> None:
    """`build --full`: Sample's full S model (113 states, 16 trajectories) and its manifest."""
    code, _, err = run_cli(["build", "sample", "--full", "--variant", "S", "--out", str(tmp_path)])
    assert code == 0, err
    assert [f.name for f in tmp_path.glob("*.POMDP")] == ["sample-S-full.POMDP"]
    assert read_pomdp(tmp_path / "sample-S-full.POMDP").n_states == 113
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["full"] is True and len(manifest["models"]) == 1
    model = manifest["models"][0]
    assert model["perspective"] == "full" and len(model["trajectories"]) == 16
    assert {s["perspective"] for s in model["states"]} == {"H", "A", "B", "C", "D", None}


def test_location_observations_write_loc_models(tmp_path: Path) -> None:
    """`build --location-observations` writes `-loc` files whose observations are pairs."""
    code, _, err = run_cli(
        ["build", "two-starts", "--location-observations", "--out", str(tmp_path)]
    )
    assert code == 0, err
    model = read_pomdp(tmp_path / "two-starts-D-H1-loc.POMDP")
    assert "left_r0c1" in model.observations and "left" not in model.observations
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["location_observations"] is True and len(manifest["models"]) == 6
