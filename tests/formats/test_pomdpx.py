"""POMDPX: write -> read gives the same arrays, a hand-written file in APPL's style reads
as worked out by hand, and files outside the schema or the flat shape are refused with
their line."""

from __future__ import annotations

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.ate.build import build_ate_model
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import FormatError, PomdpxError
from atepomdp.formats import read_model, write_model
from atepomdp.formats.pomdpx import check_structure, format_pomdpx, parse_document, parse_pomdpx
from atepomdp.pomdp.examples import corridor, tiger
from atepomdp.pomdp.model import TabularPOMDP


def _same(a: TabularPOMDP, b: TabularPOMDP) -> None:
    assert (a.states, a.actions, a.observations) == (b.states, b.actions, b.observations)
    for field in ("T", "O", "R", "start"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert a.discount == b.discount


def _random_model(seed: int) -> TabularPOMDP:
    """A dense model with awkward numbers (every entry non-zero)."""
    rng = np.random.default_rng(seed)
    T = rng.dirichlet(np.ones(4), size=(3, 4))
    O = rng.dirichlet(np.ones(3), size=(3, 4))  # noqa: E741
    R = rng.normal(size=(3, 4)) * 7.3
    return TabularPOMDP(
        [f"s{i}" for i in range(4)], ["x", "y", "z"], ["o1", "o2", "o3"], T, O, R, 0.93,
        rng.dirichlet(np.ones(4)),
    )  # fmt: skip


@pytest.mark.parametrize(
    "make",
    [
        tiger,
        corridor,
        lambda: _random_model(1),
        lambda: build_ate_model(learn_behaviours(layouts.load("sample")), "H").pomdp,
    ],
    ids=["tiger", "corridor", "random", "sample-ate"],
)
def test_pomdp_to_pomdpx_to_model_keeps_every_array(make, tmp_path):
    model = make()
    write_model(model, tmp_path / "m.POMDP")
    original = read_model(tmp_path / "m.POMDP")
    write_model(original, tmp_path / "m.pomdpx")
    back = read_model(tmp_path / "m.pomdpx")
    _same(original, back)
    check_structure(parse_document((tmp_path / "m.pomdpx").read_text()))


HAND_WRITTEN = """<?xml version="1.0" encoding="ISO-8859-1"?>
<pomdpx version="0.1" id="lamp" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
        xsi:noNamespaceSchemaLocation="pomdpx.xsd">
  <Description>A lamp that the robot moves between three places</Description>
  <Discount>0.95</Discount>
  <Variable>
    <StateVar vnamePrev="place_0" vnameCurr="place_1">
      <NumValues>3</NumValues>
    </StateVar>
    <ObsVar vname="light"><ValueEnum>dark bright</ValueEnum></ObsVar>
    <ActionVar vname="act"><ValueEnum>stay move</ValueEnum></ActionVar>
    <RewardVar vname="effort"/>
    <RewardVar vname="goal"/>
  </Variable>
  <InitialStateBelief>
    <CondProb><Var>place_0</Var><Parent>null</Parent>
      <Parameter type="TBL">
        <Entry><Instance>-</Instance><ProbTable>0.5 0.5 0</ProbTable></Entry>
      </Parameter>
    </CondProb>
  </InitialStateBelief>
  <StateTransitionFunction>
    <CondProb><Var>place_1</Var><Parent>place_0 act</Parent>
      <Parameter>
        <Entry><Instance>- stay -</Instance><ProbTable>identity</ProbTable></Entry>
        <Entry><Instance>* move -</Instance><ProbTable>0.0 0.5 0.5</ProbTable></Entry>
        <Entry><Instance>s2 move -</Instance><ProbTable>1.0 0.0 0.0</ProbTable></Entry>
      </Parameter>
    </CondProb>
  </StateTransitionFunction>
  <ObsFunction>
    <CondProb><Var>light</Var><Parent>act place_1</Parent>
      <Parameter type="TBL">
        <Entry><Instance>* - -</Instance><ProbTable>0.9 0.1 0.5 0.5 0.1 0.9</ProbTable></Entry>
        <Entry><Instance>move s1 dark</Instance><ProbTable>0.2</ProbTable></Entry>
        <Entry><Instance>move s1 bright</Instance><ProbTable>0.8</ProbTable></Entry>
      </Parameter>
    </CondProb>
  </ObsFunction>
  <RewardFunction>
    <Func><Var>effort</Var><Parent>act</Parent>
      <Parameter type="TBL">
        <Entry><Instance>-</Instance><ValueTable>0 -1</ValueTable></Entry>
      </Parameter>
    </Func>
    <Func><Var>goal</Var><Parent>place_1</Parent>
      <Parameter type="TBL">
        <Entry><Instance>s2</Instance><ValueTable>10</ValueTable></Entry>
      </Parameter>
    </Func>
  </RewardFunction>
</pomdpx>
"""


def test_a_hand_written_file_reads_as_worked_out_by_hand():
    m = parse_pomdpx(HAND_WRITTEN)
    assert m.states == ["s0", "s1", "s2"]
    assert m.actions == ["stay", "move"] and m.observations == ["dark", "bright"]
    assert m.discount == 0.95
    assert np.array_equal(m.start, [0.5, 0.5, 0.0])
    assert np.array_equal(m.T[0], np.eye(3))
    assert np.array_equal(m.T[1], [[0, 0.5, 0.5], [0, 0.5, 0.5], [1, 0, 0]])
    assert np.array_equal(m.O[0], [[0.9, 0.1], [0.5, 0.5], [0.1, 0.9]])
    assert np.array_equal(m.O[1], [[0.9, 0.1], [0.2, 0.8], [0.1, 0.9]])
    # effort by action, plus 10 for arriving at s2: stay 0 + T·goal, move -1 + T·goal
    assert np.allclose(m.R, [[0, 0, 10], [-1 + 5, -1 + 5, -1 + 0]])
    assert m.header == ["A lamp that the robot moves between three places"]


@pytest.mark.parametrize(
    ("old", "new", "message", "at"),
    [
        ("<Discount>0.95</Discount>", "", r"<pomdpx> needs a <Discount>", "<pomdpx"),
        ("<Discount>0.95</Discount>", "<Discount>0.95</Discount><Horizon>4</Horizon>",
         r"<Horizon> is not allowed in <pomdpx>", "<Horizon>"),
        ('<RewardVar vname="goal"/>',
         '<StateVar vnamePrev="b0" vnameCurr="b1"><NumValues>2</NumValues></StateVar>',
         r"2 state variables: only flat models", '<StateVar vnamePrev="b0"'),
        ('<Parameter type="TBL">\n        <Entry><Instance>* - -',
         '<Parameter type="DD">\n        <Entry><Instance>* - -',
         r"decision-diagram \(DD\) parameters are not supported", '<Parameter type="DD">'),
        ("<Instance>move s1 dark</Instance>", "<Instance>move s1</Instance>",
         r"the instance has 2 values, expected 3", "<Instance>move s1</Instance>"),
        ("<Instance>move s1 dark</Instance>", "<Instance>move s7 dark</Instance>",
         r"'s7' is not a value of place_1", "<Instance>move s7"),
        ("0.0 0.5 0.5", "0.0 0.5 0.4",
         r"<StateTransitionFunction>: a distribution for \(move, s0\) sums to 0.9",
         "<CondProb><Var>place_1"),
        ("1.0 0.0 0.0", "1.0 0.0", r"2 numbers, expected 3", "1.0 0.0<"),
        ("<Var>light</Var>", "<Var>sound</Var>", r"<Var> is 'sound', expected 'light'",
         "<Var>sound"),
        ("<ObsVar vname", "<ObsVar name", r"<ObsVar> needs the attribute vname", "<ObsVar name"),
        ("</pomdpx>", "</pomdp>", r"not well-formed XML: mismatched tag", "</pomdp>"),
    ],
)  # fmt: skip
def test_files_outside_the_schema_or_the_flat_shape_are_refused(old, new, message, at):
    assert old in HAND_WRITTEN
    text = HAND_WRITTEN.replace(old, new)
    line = text[: text.index(at)].count("\n") + 1
    with pytest.raises(PomdpxError, match=message) as caught:
        parse_pomdpx(text, "lamp.pomdpx")
    assert caught.value.file == "lamp.pomdpx"
    assert caught.value.line == line


def test_written_files_name_their_shorthands():
    text = format_pomdpx(tiger(), "tiger")
    assert 'id="tiger"' in text
    assert "<Instance>listen - -</Instance>" in text and "<ProbTable>identity</ProbTable>" in text
    assert "<ProbTable>uniform</ProbTable>" in text


def test_model_files_are_chosen_by_suffix(tmp_path):
    with pytest.raises(FormatError, match=r"unknown model format '\.xml'"):
        write_model(tiger(), tmp_path / "tiger.xml")
    write_model(tiger(), tmp_path / "upper.POMDPX")
    _same(read_model(tmp_path / "upper.POMDPX"), tiger())
