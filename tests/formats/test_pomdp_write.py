"""The .POMDP writer: exact round trips, fixed-point numbers, `*` where it shortens,
the header, names the original accepts, atomic writes."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.ate.build import build_ate_model
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import ModelError
from atepomdp.formats.pomdp_read import parse_pomdp, read_pomdp
from atepomdp.formats.pomdp_write import format_pomdp, write_pomdp
from atepomdp.pomdp.examples import EXAMPLES, corridor, tiger
from atepomdp.pomdp.model import TabularPOMDP

NUMBER = re.compile(r"(?<![A-Za-z0-9_-])[+-]?[0-9][0-9.eE+-]*")
ORIGINAL_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")


def assert_same(a: TabularPOMDP, b: TabularPOMDP) -> None:
    """Names, discount and every array identical."""
    assert (a.states, a.actions, a.observations) == (b.states, b.actions, b.observations)
    assert a.discount == b.discount
    for key in ("T", "O", "R", "start"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)


def assert_original_readable(text: str) -> None:
    """Fixed-point numbers only (no exponents) and names of the original's form."""
    body = "\n".join(line.split("#")[0] for line in text.splitlines())
    for token in NUMBER.findall(body):
        assert re.fullmatch(r"-?[0-9]+(\.[0-9]+)?", token), token


@pytest.mark.parametrize("name", layouts.names())
@pytest.mark.parametrize("variant", ["D", "S"])
def test_every_generated_model_round_trips(name: str, variant: str) -> None:
    """write -> read gives the same arrays for every perspective of every layout."""
    layout = layouts.load(name)
    behaviours = learn_behaviours(layout)
    for perspective in layout.perspectives():
        model = build_ate_model(behaviours, perspective, variant).pomdp
        text = format_pomdp(model)
        back = parse_pomdp(text)
        assert_same(model, back)
        assert back.header == model.header
        assert_original_readable(text)
        for names in (back.states, back.actions, back.observations):
            assert all(ORIGINAL_NAME.match(n) for n in names)


def test_ate_file_is_sparse_with_wildcards() -> None:
    """The lines the brief names, a start line, and one line per wait step."""
    behaviours = learn_behaviours(layouts.load("sample"))
    model = build_ate_model(behaviours, "H", "D")
    text = format_pomdp(model.pomdp)
    lines = text.splitlines()
    assert "T: human_A : * : terminal 1.0" in lines
    assert "O: * : terminal : none 1.0" in lines
    assert "start include: t1_A_0 t2_B_0 t3_C_0 t4_D_0" in lines
    assert sum(line.startswith("T: wait : ") for line in lines) == 20
    assert not any(line.endswith(" 0.0") for line in lines if line[:2] in ("T:", "O:"))
    # one line per end state for O; for T the 20 steps, the 5 rows shared by every action
    # (the last states and terminal) and one `*` line per task action
    assert sum(line.startswith("O: ") for line in lines) == 25
    assert sum(line.startswith("T: ") for line in lines) == 20 + 5 + 4


def test_header_names_layout_perspective_trajectories_and_rewards() -> None:
    """The comment block at the top says where the model comes from."""
    behaviours = learn_behaviours(layouts.load("sample"))
    model = build_ate_model(behaviours, "B", "S")
    text = format_pomdp(model.pomdp)
    head = [line for line in text.splitlines() if line.startswith("#")][:20]
    joined = "\n".join(head)
    for words in (
        "layout: sample",
        "perspective: B",
        "variant: S",
        "rewards: wait -1",
        "preference (rank 0 first): A C D",
        "horizon",
    ):
        assert words in joined
    for t in model.trajectories:
        assert any(line.endswith(" ".join(t.labels)) for line in head)


@pytest.mark.parametrize(
    "model",
    [*(build() for build in EXAMPLES.values()), corridor(cells=5)],
    ids=[*EXAMPLES, "corridor5"],
)
def test_examples_round_trip(model: TabularPOMDP) -> None:
    """Dense, uniform and identity blocks come back exactly."""
    back = parse_pomdp(format_pomdp(model))
    assert_same(model, back)
    assert back.header == model.header
    assert_original_readable(format_pomdp(model))


def test_awkward_numbers_round_trip_in_fixed_point() -> None:
    """Tiny, huge and repeating numbers are written without exponents and read back exactly."""
    m = tiger()
    m.O[0] = [[1 - 1e-7, 1e-7], [1 / 3, 2 / 3]]
    m.R[0] = [-1e-9, 123456789.125]
    m.R[1, 0] = -0.0
    m.start = np.array([0.1, 0.9])
    text = format_pomdp(m)
    assert_original_readable(text)
    assert "0.0000001" in text and "-0.000000001" in text
    assert_same(m, parse_pomdp(text))


@pytest.mark.reference
def test_reference_problems_round_trip(reference_dir: Path) -> None:
    """Every problem the original reads: T, O and start exact; R as well up to the 1e-5
    row tolerance (a reward is scaled by its row's mass on reading, like the original)."""
    for path in sorted((reference_dir / "problems").glob("*.POMDP")):
        if path.stem in ("ejs4", "ejs5", "ejs6", "ejs7"):
            continue  # the original rejects these (`values: rewards`)
        model = read_pomdp(path)
        back = parse_pomdp(format_pomdp(model))
        for key in ("T", "O", "start"):
            np.testing.assert_array_equal(getattr(model, key), getattr(back, key))
        np.testing.assert_allclose(back.R, model.R, rtol=2e-5, atol=1e-12)


def test_write_is_atomic_and_refuses_invalid_models(tmp_path: Path) -> None:
    """The file appears whole; an invalid model raises before anything is written."""
    target = tmp_path / "tiger.POMDP"
    target.write_text("old")
    write_pomdp(tiger(), target)
    assert_same(tiger(), read_pomdp(target))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tiger.POMDP"]
    bad = tiger()
    bad.T[0, 0] = [0.5, 0.4]
    with pytest.raises(ModelError):
        write_pomdp(bad, tmp_path / "bad.POMDP")
    assert not (tmp_path / "bad.POMDP").exists()


def test_a_remembered_text_follows_the_model_content() -> None:
    """The writer remembers texts by content: a model changed in place (a reward, a
    transition, a name) gets its new text, never the old one; an equal copy the same."""
    model = tiger()
    first = format_pomdp(model)
    model.R[0, 0] = -7.25
    changed = format_pomdp(model)
    assert changed != first and "-7.25" in changed
    assert parse_pomdp(changed).R[0, 0] == -7.25
    model.T[0, 0] = [0.5, 0.5]
    assert format_pomdp(model) != changed
    model.states[0] = "left_door"
    assert "left_door" in format_pomdp(model)
    fresh = tiger()
    assert format_pomdp(fresh) == first
    fresh.R[0, 0] = np.nan
    with pytest.raises(ModelError):
        format_pomdp(fresh)  # an invalid model is refused, not served from memory
