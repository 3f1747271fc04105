"""POMDPX (the XML format of APPL/SARSOP) for flat tabular models: read and write.

A POMDPX file describes a factored model: state variables with a previous and a current
name (``vnamePrev``/``vnameCurr``), observation, action and reward variables, and
conditional tables (``<CondProb>``, rewards ``<Func>``) whose ``<Entry>`` lines name one
value per parent variable and then the variable itself. In an ``<Instance>``, ``*``
stands for every value (the same table for each) and ``-`` for every value in turn (the
table lists them, the last ``-`` varying fastest); a ``<ProbTable>`` may say
``identity`` or ``uniform``. Later entries override earlier ones; unset entries are 0.

What this module reads: one partially observable state variable, one action variable,
one observation variable and any number of reward functions (added up), with table
(``TBL``) parameters; transitions may depend on the action and the previous state,
observations on the action and the current state, rewards on the action and the
previous and current state (folded into R[a, s] = Σ_s' T r). Anything else (several
state variables, fully observable ones, decision-diagram ``DD`` parameters, a model
without observations) is refused with the reason. Values given by ``<NumValues>`` are
named ``s0, s1, ...`` (states), ``a0, ...`` (actions), ``o0, ...`` (observations).

What it writes: the same flat shape (variables ``state_0``/``state_1``, ``action``,
``obs``, ``reward``), sparse where that is shorter, numbers that read back exactly.
`check_structure` holds a parsed document to the element and attribute rules of the
POMDPX schema; both directions run it.
"""

from __future__ import annotations

import os
import re
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from atepomdp._io import write_text
from atepomdp.errors import PomdpxError
from atepomdp.formats.pomdp_write import fixed
from atepomdp.pomdp.model import PROB_TOLERANCE, TabularPOMDP

#: Names the writer gives the variables of a flat model.
STATE_PREV, STATE_CURR, ACTION, OBSERVATION, REWARD = (
    "state_0",
    "state_1",
    "action",
    "obs",
    "reward",
)

#: Rows with more non-zero entries than this are written whole (``a s -``).
ROW_FORM_AFTER = 4

#: The children the schema allows under each element, and which of them are required.
_CHILDREN: dict[str, tuple[set[str], set[str]]] = {
    "pomdpx": (
        {
            "Description",
            "Discount",
            "Variable",
            "InitialStateBelief",
            "StateTransitionFunction",
            "ObsFunction",
            "RewardFunction",
        },
        {"Discount", "Variable", "StateTransitionFunction", "RewardFunction"},
    ),
    "Variable": ({"StateVar", "ObsVar", "ActionVar", "RewardVar"}, {"StateVar", "RewardVar"}),
    "StateVar": ({"ValueEnum", "NumValues"}, set()),
    "ObsVar": ({"ValueEnum", "NumValues"}, set()),
    "ActionVar": ({"ValueEnum", "NumValues"}, set()),
    "RewardVar": (set(), set()),
    "InitialStateBelief": ({"CondProb"}, {"CondProb"}),
    "StateTransitionFunction": ({"CondProb"}, {"CondProb"}),
    "ObsFunction": ({"CondProb"}, {"CondProb"}),
    "RewardFunction": ({"Func"}, {"Func"}),
    "CondProb": ({"Var", "Parent", "Parameter"}, {"Var", "Parent", "Parameter"}),
    "Func": ({"Var", "Parent", "Parameter"}, {"Var", "Parent", "Parameter"}),
    "Parameter": ({"Entry"}, set()),
    "Entry": ({"Instance", "ProbTable", "ValueTable"}, {"Instance"}),
}
#: The schema's order of elements, in which missing ones are reported.
_ORDER = (
    "Description", "Discount", "Variable", "StateVar", "ObsVar", "ActionVar", "RewardVar",
    "InitialStateBelief", "StateTransitionFunction", "ObsFunction", "RewardFunction",
    "CondProb", "Func", "Var", "Parent", "Parameter", "Entry", "Instance",
)  # fmt: skip
#: Required attributes per element.
_ATTRIBUTES: dict[str, set[str]] = {
    "StateVar": {"vnamePrev", "vnameCurr"},
    "ObsVar": {"vname"},
    "ActionVar": {"vname"},
    "RewardVar": {"vname"},
}
#: Elements that hold only text.
_TEXT_ONLY = {
    "Description",
    "Discount",
    "ValueEnum",
    "NumValues",
    "Var",
    "Parent",
    "Instance",
    "ProbTable",
    "ValueTable",
}
_ONCE = _TEXT_ONLY | {
    "Variable",
    "InitialStateBelief",
    "StateTransitionFunction",
    "ObsFunction",
    "RewardFunction",
    "Parameter",
}

_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")


@dataclass
class Element:
    """A parsed XML element with where it starts (1-based line and column)."""

    tag: str
    attrib: dict[str, str]
    line: int
    column: int
    children: list[Element] = field(default_factory=list)
    text: str = ""

    def find(self, tag: str) -> Element | None:
        """The first child with this tag, or None."""
        return next((c for c in self.children if c.tag == tag), None)

    def findall(self, tag: str) -> list[Element]:
        """Every child with this tag, in order."""
        return [c for c in self.children if c.tag == tag]


def parse_document(text: str | bytes, source: str = "<string>") -> Element:
    """The element tree of an XML text, each element with its line and column."""
    parser = xml.parsers.expat.ParserCreate()
    stack: list[Element] = []
    root: list[Element] = []

    def start(tag: str, attrib: dict[str, str]) -> None:
        element = Element(
            tag, dict(attrib), parser.CurrentLineNumber, parser.CurrentColumnNumber + 1
        )
        if stack:
            stack[-1].children.append(element)
        else:
            root.append(element)
        stack.append(element)

    def end(tag: str) -> None:
        stack.pop()

    def data(chunk: str) -> None:
        if stack:
            stack[-1].text += chunk

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = data
    try:
        parser.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        message = xml.parsers.expat.ErrorString(exc.code)
        raise PomdpxError(
            f"not well-formed XML: {message}", source, exc.lineno, exc.offset + 1
        ) from None
    return root[0]


def check_structure(root: Element, source: str = "<string>") -> None:
    """Hold a document to the POMDPX schema's structure: the root, which children each
    element may and must have, required attributes, text-only elements, parameter types."""
    if root.tag != "pomdpx":
        raise PomdpxError(
            f"the root element is <{root.tag}>, expected <pomdpx>", source, root.line, root.column
        )
    _check_element(root, source)


def _check_element(element: Element, source: str) -> None:
    """The rules for one element, then its children."""
    where = (source, element.line, element.column)
    for name in sorted(_ATTRIBUTES.get(element.tag, set()) - set(element.attrib)):
        raise PomdpxError(f"<{element.tag}> needs the attribute {name}", *where)
    if element.tag in _TEXT_ONLY:
        if element.children:
            child = element.children[0]
            raise PomdpxError(
                f"<{element.tag}> holds text only, found <{child.tag}>",
                source,
                child.line,
                child.column,
            )
        return
    allowed, required = _CHILDREN.get(element.tag, (set(), set()))
    if element.tag not in _CHILDREN:
        raise PomdpxError(f"<{element.tag}> is not an element of POMDPX", *where)
    if element.text.strip():
        raise PomdpxError(
            f"<{element.tag}> holds elements, not text {element.text.strip()[:20]!r}", *where
        )
    seen: set[str] = set()
    for child in element.children:
        if child.tag not in allowed:
            raise PomdpxError(
                f"<{child.tag}> is not allowed in <{element.tag}> "
                f"(allowed: {', '.join(sorted(allowed))})",
                source,
                child.line,
                child.column,
            )
        if child.tag in _ONCE and child.tag in seen:
            raise PomdpxError(
                f"<{child.tag}> appears twice in <{element.tag}>", source, child.line, child.column
            )
        seen.add(child.tag)
    for name in [n for n in _ORDER if n in required - seen]:
        raise PomdpxError(f"<{element.tag}> needs a <{name}>", *where)
    if element.tag in {"StateVar", "ObsVar", "ActionVar"} and len(seen) != 1:
        raise PomdpxError(
            f"<{element.tag}> needs exactly one of <ValueEnum> and <NumValues>", *where
        )
    if element.tag == "Parameter" and element.attrib.get("type", "TBL") not in ("TBL", "DD"):
        raise PomdpxError(
            f"<Parameter> type {element.attrib['type']!r} is neither TBL nor DD", *where
        )
    if element.tag == "Entry":
        tables = seen & {"ProbTable", "ValueTable"}
        if len(tables) != 1:
            raise PomdpxError("<Entry> needs one <ProbTable> or <ValueTable>", *where)
    for child in element.children:
        _check_element(child, source)


# ---- reading ----------------------------------------------------------------------------


@dataclass
class _Variable:
    """A variable of the file: its name(s) and value names."""

    name: str
    values: list[str]
    element: Element

    def index(self, token: str, source: str, at: Element) -> int:
        """The index of a value named in an instance (by name, or by position)."""
        if token in self._positions:
            return self._positions[token]
        raise PomdpxError(
            f"{token!r} is not a value of {self.name} ({', '.join(self.values[:8])}"
            + (", ..." if len(self.values) > 8 else "")
            + ")",
            source,
            at.line,
            at.column,
        )

    def __post_init__(self) -> None:
        self._positions = {v: i for i, v in enumerate(self.values)}


def _values(element: Element, prefix: str, source: str) -> list[str]:
    """The value names of a variable: its ValueEnum, or prefix0..prefixN-1."""
    enum = element.find("ValueEnum")
    if enum is not None:
        values = enum.text.split()
        if not values:
            raise PomdpxError("<ValueEnum> is empty", source, enum.line, enum.column)
        if len(set(values)) != len(values):
            twice = next(v for v in values if values.count(v) > 1)
            raise PomdpxError(f"value {twice!r} appears twice", source, enum.line, enum.column)
        return values
    count = element.find("NumValues")
    assert count is not None  # check_structure guarantees one of the two
    try:
        n = int(count.text.strip())
    except ValueError:
        raise PomdpxError(
            f"<NumValues> is not an integer: {count.text.strip()!r}",
            source,
            count.line,
            count.column,
        ) from None
    if n < 1:
        raise PomdpxError(
            f"<NumValues> must be at least 1, got {n}", source, count.line, count.column
        )
    return [f"{prefix}{i}" for i in range(n)]


def _numbers(element: Element, source: str) -> list[float]:
    """The numbers of a table element."""
    out = []
    for token in element.text.split():
        if not _NUMBER.match(token):
            raise PomdpxError(f"not a number: {token!r}", source, element.line, element.column)
        out.append(float(token))
    return out


class _Reader:
    """One POMDPX document turned into arrays."""

    def __init__(self, root: Element, source: str) -> None:
        self.root = root
        self.source = source
        variable = root.find("Variable")
        assert variable is not None
        states = variable.findall("StateVar")
        if len(states) != 1:
            self._fail(
                f"{len(states)} state variables: only flat models with one state variable "
                "are read (a factored model must be flattened first)",
                states[1] if len(states) > 1 else variable,
            )
        state = states[0]
        if state.attrib.get("fullyObs", "false").strip().lower() == "true":
            self._fail(
                "a fully observable state variable (an MDP or MOMDP) is not supported", state
            )
        values = _values(state, "s", source)
        self.prev = _Variable(state.attrib["vnamePrev"], values, state)
        self.curr = _Variable(state.attrib["vnameCurr"], values, state)
        actions = variable.findall("ActionVar")
        if len(actions) != 1:
            self._fail(f"{len(actions)} action variables: exactly one is supported", variable)
        self.action = _Variable(
            actions[0].attrib["vname"], _values(actions[0], "a", source), actions[0]
        )
        observations = variable.findall("ObsVar")
        if len(observations) != 1:
            self._fail(
                f"{len(observations)} observation variables: exactly one is supported", variable
            )
        self.obs = _Variable(
            observations[0].attrib["vname"], _values(observations[0], "o", source), observations[0]
        )
        self.rewards = {r.attrib["vname"] for r in variable.findall("RewardVar")}
        names = [self.prev.name, self.curr.name, self.action.name, self.obs.name, *self.rewards]
        if len(set(names)) != len(names):
            self._fail(f"variable names must differ: {', '.join(names)}", variable)

    def _fail(self, message: str, at: Element) -> NoReturn:
        raise PomdpxError(message, self.source, at.line, at.column)

    def _table(
        self, holder: Element, child: _Variable | None, parents_allowed: list[_Variable], what: str
    ) -> tuple[np.ndarray, list[_Variable]]:
        """Fill the dense table of one CondProb/Func: axes = its parents in file order,
        then the child (when it has one); returns the array and those variables."""
        var_el = holder.find("Var")
        parent_el = holder.find("Parent")
        parameter = holder.find("Parameter")
        assert var_el is not None and parent_el is not None and parameter is not None
        if parameter.attrib.get("type", "TBL") != "TBL":
            self._fail(f"{what}: decision-diagram (DD) parameters are not supported", parameter)
        tokens = parent_el.text.split()
        if tokens == ["null"]:
            tokens = []
        by_name = {v.name: v for v in parents_allowed}
        parents: list[_Variable] = []
        for token in tokens:
            if token not in by_name:
                allowed = ", ".join(by_name) or "none"
                self._fail(
                    f"{what}: {token!r} cannot be a parent here (allowed: {allowed})", parent_el
                )
            if by_name[token] in parents:
                self._fail(f"{what}: parent {token!r} named twice", parent_el)
            parents.append(by_name[token])
        dims = [*parents, *([child] if child is not None else [])]
        table = np.zeros([len(v.values) for v in dims])
        for entry in parameter.findall("Entry"):
            self._entry(entry, table, dims, child, what)
        return table, parents

    def _entry(
        self,
        entry: Element,
        table: np.ndarray,
        dims: list[_Variable],
        child: _Variable | None,
        what: str,
    ) -> None:
        """Apply one <Entry> to the table."""
        instance = entry.find("Instance")
        assert instance is not None
        tokens = instance.text.split()
        if len(tokens) != len(dims):
            names = " ".join(v.name for v in dims)
            self._fail(
                f"{what}: the instance has {len(tokens)} values, expected {len(dims)} ({names})",
                instance,
            )
        index: list[int | slice] = []
        listed: list[int] = []  # axes given as '-'
        for axis, (token, variable) in enumerate(zip(tokens, dims, strict=True)):
            if token in ("*", "-"):
                index.append(slice(None))
                if token == "-":
                    listed.append(axis)
            else:
                index.append(variable.index(token, self.source, instance))
        shape = [len(dims[axis].values) for axis in listed]
        table_el = entry.find("ValueTable") if child is None else entry.find("ProbTable")
        if table_el is None:
            wanted = "<ValueTable>" if child is None else "<ProbTable>"
            self._fail(f"{what}: this entry needs a {wanted}", entry)
        word = table_el.text.strip().lower()
        place = tuple(index)
        if child is not None and word == "identity":
            if len(listed) != 2 or shape[0] != shape[1]:
                self._fail(f"{what}: 'identity' needs two '-' values of the same size", table_el)
            values: np.ndarray = np.eye(shape[0])
        elif child is not None and word == "uniform":
            if tokens[-1] not in ("*", "-"):
                self._fail(f"{what}: 'uniform' needs '*' or '-' for {dims[-1].name}", table_el)
            table[place] = 1.0 / len(child.values)
            return
        else:
            numbers = _numbers(table_el, self.source)
            expected = int(np.prod(shape)) if shape else 1
            if len(numbers) != expected:
                self._fail(
                    f"{what}: {len(numbers)} numbers, expected {expected} (one per combination "
                    "of the values given as '-')",
                    table_el,
                )
            values = np.array(numbers).reshape(shape)
        # the axes left by `place` are the '*' and '-' ones, in order: the table's values
        # go along the '-' axes and repeat along the '*' ones
        kept = [axis for axis, i in enumerate(index) if isinstance(i, slice)]
        table[place] = values.reshape([len(dims[a].values) if a in listed else 1 for a in kept])

    def _one(self, tag: str, inner: str) -> Element | None:
        """The single CondProb/Func of a section (None when the section is absent)."""
        section = self.root.find(tag)
        if section is None:
            return None
        items = section.findall(inner)
        if len(items) != 1:
            self._fail(
                f"<{tag}> has {len(items)} <{inner}>: one per variable of a flat model", section
            )
        return items[0]

    def _arranged(
        self, table: np.ndarray, parents: list[_Variable], order: list[_Variable], has_child: bool
    ) -> np.ndarray:
        """The table with axes in ``order`` (then the child), broadcasting absent parents."""
        for variable in order:
            if variable not in parents:
                table = table[np.newaxis, ...]
                parents = [variable, *parents]
        axes = [parents.index(v) for v in order]
        if has_child:
            axes.append(len(parents))
        table = np.transpose(table, axes)
        shape = [len(v.values) for v in order] + ([table.shape[-1]] if has_child else [])
        arranged: np.ndarray = np.broadcast_to(table, shape).copy()
        return arranged

    def model(self) -> TabularPOMDP:
        """The flat TabularPOMDP the file describes."""
        n_s, n_a = len(self.prev.values), len(self.action.values)
        discount_el = self.root.find("Discount")
        assert discount_el is not None
        try:
            discount = float(discount_el.text.strip())
        except ValueError:
            self._fail(f"<Discount> is not a number: {discount_el.text.strip()!r}", discount_el)
        if not 0.0 <= discount <= 1.0:
            self._fail(f"<Discount> {discount} is outside [0, 1]", discount_el)
        initial = self._one("InitialStateBelief", "CondProb")
        if initial is None:
            start = np.full(n_s, 1.0 / n_s)
        else:
            self._expect_var(initial, self.prev, "<InitialStateBelief>")
            table, _ = self._table(initial, self.prev, [], "<InitialStateBelief>")
            start = table
            self._check_sums(start[None, :], "<InitialStateBelief>", initial, [], [])
        transition = self._one("StateTransitionFunction", "CondProb")
        assert transition is not None
        self._expect_var(transition, self.curr, "<StateTransitionFunction>")
        table, parents = self._table(
            transition, self.curr, [self.action, self.prev], "<StateTransitionFunction>"
        )
        T = self._arranged(table, parents, [self.action, self.prev], True)
        self._check_sums(
            T, "<StateTransitionFunction>", transition, self.action.values, self.prev.values
        )
        observation = self._one("ObsFunction", "CondProb")
        if observation is None:
            self._fail("no <ObsFunction>: a model without observations is not a POMDP", self.root)
        self._expect_var(observation, self.obs, "<ObsFunction>")
        table, parents = self._table(
            observation, self.obs, [self.action, self.curr], "<ObsFunction>"
        )
        O = self._arranged(table, parents, [self.action, self.curr], True)  # noqa: E741
        self._check_sums(O, "<ObsFunction>", observation, self.action.values, self.curr.values)
        section = self.root.find("RewardFunction")
        assert section is not None
        R = np.zeros((n_a, n_s))
        for func in section.findall("Func"):
            var_el = func.find("Var")
            assert var_el is not None
            if var_el.text.strip() not in self.rewards:
                self._fail(f"<Func> Var {var_el.text.strip()!r} is not a RewardVar", var_el)
            table, parents = self._table(
                func, None, [self.action, self.prev, self.curr], "<RewardFunction>"
            )
            if self.curr in parents:  # r(a, s, s'): its expectation over s'
                full = self._arranged(table, parents, [self.action, self.prev, self.curr], False)
                R += np.einsum("ast,ast->as", T, full)
            else:  # r(a, s) as it is, so a written R reads back exactly
                R += self._arranged(table, parents, [self.action, self.prev], False)
        description = self.root.find("Description")
        header = (
            [line.strip() for line in description.text.strip().splitlines()]
            if description is not None
            else []
        )
        return TabularPOMDP(
            list(self.prev.values),
            list(self.action.values),
            list(self.obs.values),
            T,
            O,
            R,
            discount,
            start,
            header=[h for h in header if h],
        )

    def _expect_var(self, holder: Element, variable: _Variable, what: str) -> None:
        """The CondProb's <Var> must name ``variable``."""
        var_el = holder.find("Var")
        assert var_el is not None
        if var_el.text.strip() != variable.name:
            self._fail(
                f"{what}: <Var> is {var_el.text.strip()!r}, expected {variable.name!r}", var_el
            )

    def _check_sums(
        self, X: np.ndarray, what: str, at: Element, actions: list[str], rows: list[str]
    ) -> None:
        """Every distribution of the table must sum to 1 (within the model's tolerance)."""
        sums = X.sum(axis=-1)
        bad = np.argwhere(np.abs(sums - 1.0) > PROB_TOLERANCE)
        if np.any(X < 0):
            self._fail(f"{what}: a negative probability", at)
        if bad.size:
            where = tuple(int(i) for i in bad[0])
            label = ""
            if len(where) == 2:
                label = f" for ({actions[where[0]]}, {rows[where[1]]})"
            self._fail(f"{what}: a distribution{label} sums to {float(sums[where]):.6g}, not 1", at)


def parse_pomdpx(text: str | bytes, source: str = "<string>") -> TabularPOMDP:
    """A TabularPOMDP from the text of a POMDPX file (PomdpxError with file, line, column)."""
    root = parse_document(text, source)
    check_structure(root, source)
    return _Reader(root, source).model()


def read_pomdpx(path: str | os.PathLike[str]) -> TabularPOMDP:
    """Read a POMDPX file into a TabularPOMDP."""
    return parse_pomdpx(Path(path).read_bytes(), str(path))


# ---- writing ----------------------------------------------------------------------------


def _tag(name: str, text: str, indent: int) -> str:
    """One text-only element on its own line."""
    return f"{' ' * indent}<{name}>{escape(text)}</{name}>"


def _entry(instance: str, table: str, indent: int, kind: str = "ProbTable") -> list[str]:
    """One <Entry> of a table."""
    pad = " " * indent
    return [
        f"{pad}<Entry>",
        _tag("Instance", instance, indent + 2),
        _tag(kind, table, indent + 2),
        f"{pad}</Entry>",
    ]


def _numbers_text(values: np.ndarray) -> str:
    """Numbers separated by spaces, each reading back as the same double."""
    return " ".join(fixed(v) for v in np.asarray(values).reshape(-1))


def _probability_entries(
    X: np.ndarray, actions: list[str], rows: list[str], columns: list[str], indent: int
) -> list[str]:
    """Entries of T (X[a, s, s']) or O (X[a, s', z]): a whole action's matrix as
    identity/uniform/one shared row where it is one, whole when mostly non-zero, else row
    by row, sparse."""
    lines: list[str] = []
    n_r, n_c = X.shape[1], X.shape[2]
    for a, action in enumerate(actions):
        M = X[a]
        if n_r == n_c and np.array_equal(M, np.eye(n_r)):
            lines += _entry(f"{action} - -", "identity", indent)
        elif np.all(np.equal(M, 1.0 / n_c)):
            lines += _entry(f"{action} * -", "uniform", indent)
        elif np.all(np.equal(M, M[:1])):
            lines += _entry(f"{action} * -", _numbers_text(M[0]), indent)
        elif np.count_nonzero(M) > M.size // 2:
            lines += _entry(f"{action} - -", _numbers_text(M), indent)
        else:
            for r, row_name in enumerate(rows):
                nonzero = np.flatnonzero(M[r])
                if len(nonzero) > ROW_FORM_AFTER:
                    lines += _entry(f"{action} {row_name} -", _numbers_text(M[r]), indent)
                else:
                    for c in nonzero:
                        lines += _entry(f"{action} {row_name} {columns[c]}", fixed(M[r, c]), indent)
    return lines


def _reward_entries(R: np.ndarray, actions: list[str], states: list[str], indent: int) -> list[str]:
    """Entries of R[a, s]: one value for an action that pays the same everywhere, else
    the non-zero values (or the whole row when there are many)."""
    lines: list[str] = []
    for a, action in enumerate(actions):
        row = R[a]
        if np.all(row == row[0]):
            if row[0] != 0.0:
                lines += _entry(f"{action} *", fixed(row[0]), indent, "ValueTable")
            continue
        nonzero = np.flatnonzero(row)
        if len(nonzero) > ROW_FORM_AFTER:
            lines += _entry(f"{action} -", _numbers_text(row), indent, "ValueTable")
        else:
            for s in nonzero:
                lines += _entry(f"{action} {states[s]}", fixed(row[s]), indent, "ValueTable")
    return lines


def _cond(var: str, parents: str, entries: list[str], kind: str = "CondProb") -> list[str]:
    """A <CondProb> or <Func> with its table."""
    return [
        f"    <{kind}>",
        _tag("Var", var, 6),
        _tag("Parent", parents, 6),
        '      <Parameter type="TBL">',
        *entries,
        "      </Parameter>",
        f"    </{kind}>",
    ]


def format_pomdpx(model: TabularPOMDP, name: str = "model") -> str:
    """The text of a flat POMDPX file for ``model`` (validated first: ModelError if bad)."""
    model.validate()
    states, actions, observations = model.states, model.actions, model.observations
    R = np.asarray(model.R, dtype=float)
    if not np.any(R):
        # the schema needs a reward table with an entry; an all-zero model gets one 0
        rewards = _entry(f"{actions[0]} *", "0.0", 8, "ValueTable")
    else:
        rewards = _reward_entries(R, actions, states, 8)
    description = " ".join(line.strip() for line in model.header if line.strip())
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<pomdpx version="1.0" id={quoteattr(name)} '
        'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
        'xsi:noNamespaceSchemaLocation="pomdpx.xsd">',
        _tag("Description", description or "A flat tabular POMDP", 2),
        _tag("Discount", fixed(model.discount), 2),
        "  <Variable>",
        f'    <StateVar vnamePrev="{STATE_PREV}" vnameCurr="{STATE_CURR}" fullyObs="false">',
        _tag("ValueEnum", " ".join(states), 6),
        "    </StateVar>",
        f'    <ObsVar vname="{OBSERVATION}">',
        _tag("ValueEnum", " ".join(observations), 6),
        "    </ObsVar>",
        f'    <ActionVar vname="{ACTION}">',
        _tag("ValueEnum", " ".join(actions), 6),
        "    </ActionVar>",
        f'    <RewardVar vname="{REWARD}"/>',
        "  </Variable>",
        "  <InitialStateBelief>",
        *_cond(STATE_PREV, "null", _entry("-", _numbers_text(model.start), 8)),
        "  </InitialStateBelief>",
        "  <StateTransitionFunction>",
        *_cond(
            STATE_CURR,
            f"{ACTION} {STATE_PREV}",
            _probability_entries(np.asarray(model.T), actions, states, states, 8),
        ),
        "  </StateTransitionFunction>",
        "  <ObsFunction>",
        *_cond(
            OBSERVATION,
            f"{ACTION} {STATE_CURR}",
            _probability_entries(np.asarray(model.O), actions, states, observations, 8),
        ),
        "  </ObsFunction>",
        "  <RewardFunction>",
        *_cond(REWARD, f"{ACTION} {STATE_PREV}", rewards, "Func"),
        "  </RewardFunction>",
        "</pomdpx>",
        "",
    ]
    text = "\n".join(lines)
    check_structure(parse_document(text, "<written>"), "<written>")
    return text


def write_pomdpx(model: TabularPOMDP, path: str | os.PathLike[str]) -> None:
    """Write ``model`` as a POMDPX file, atomically (named after the file's stem)."""
    write_text(path, format_pomdpx(model, Path(path).stem or "model"))
