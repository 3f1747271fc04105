"""Read Cassandra ``.POMDP`` files into a TabularPOMDP: a hand-written scanner and a
recursive-descent parser for the whole grammar pomdp-solve reads.

Grammar (``*`` wildcards, and names or 0-based indices, wherever an action, state or
observation is named)::

    file      := preamble [start] entry*
    preamble  := ( "discount" ":" prob | "values" ":" ("reward" | "cost")
                 | ("states" | "actions" | "observations") ":" (INT | NAME+) )*
    start     := "start" ":" (prob{|S|} | "uniform" | NAME)
               | "start" ("include" | "exclude") ":" state+
    entry     := "T" ":" a [":" s [":" s' prob | "uniform" | prob{|S|}]
                             | "uniform" | "identity" | prob{|S|x|S|}]
               | "O" ":" a [":" s' [":" z prob | "uniform" | prob{|Z|}]
                             | "uniform" | prob{|S|x|Z|}]
               | "R" ":" a ":" s [":" s' [":" z number | number{|Z|}] | number{|S|x|Z|}]
    prob      := number in [0, 1]     number := ["+" | "-"] (INT | FLOAT)

This is the language of the vendored solver's parser (`vendor/pomdp-solve`, README "The
.POMDP grammar it reads"), which a differential test holds both to. Numbers need a
leading digit (``.5`` is rejected, as the original does); exponents are read (pomdp-solve
5.5 reads them); a sign may stand before any number, apart from it or not (a probability
or the discount must still lie in [0, 1]), but not before a count or an index. A number
run straight into a letter, ``_`` or ``.`` (``3observations``, ``1.2.3``) is one bad
token. A number must be finite (``1e999`` is refused), at most 127 characters long, and
one below the smallest normal double reads as 0. Counts and indices have at most 9 digits.
``reset`` is a reserved word the grammar does not support. Later lines override earlier
ones. Every T and O row must sum to 1 within 1e-5.

Size limit (the solver's too, so a model one refuses the other refuses): at most
`MAX_COUNT` states, actions or observations, and at most `MAX_ENTRIES` table entries
(|A||S|² + |A||S||Z| + |S||Z|, 512 MiB of doubles), checked before anything is
allocated, so a 200-byte file claiming 30000 states is refused at once. Rewards are folded into
``R[a, s] = sum_{s', z} T[a, s, s'] O[a, s', z] r(a, s, s', z)`` like the original does
(so a row that sums to 1 only within 1e-5 scales its reward); ``values: cost`` negates
them. The start belief defaults to uniform. Comment lines before the first
statement become the model's ``header``.
"""

from __future__ import annotations

import bisect
import math
import os
import re
from typing import Any

import numpy as np

from atepomdp.errors import PomdpSyntaxError
from atepomdp.pomdp.model import PROB_TOLERANCE, RESERVED_WORDS, TabularPOMDP

_KEYWORDS = RESERVED_WORDS  # the lexer reads these as keywords, never as names

#: the most states, actions or observations a model may have (the solver's limit)
MAX_COUNT = 1_000_000
#: the most table entries, |A||S|² + |A||S||Z| + |S||Z|, a model may need (the solver's)
MAX_ENTRIES = 2**26
#: the largest file either reader reads (the solver's limit)
MAX_FILE_BYTES = 2**30
_MAX_DIGITS = 9  # of a count or an index
_MAX_NUMBER_LENGTH = 127  # characters of a number, its sign included
_SMALLEST_NORMAL = 2.2250738585072014e-308
_PREAMBLE = ("discount", "values", "states", "actions", "observations")

_TOKEN = re.compile(
    r"""
    (?P<ws>[ \t\r\f\v\n]+)
  | (?P<comment>\#[^\n]*)
  | (?P<FLOAT>[0-9]+(?:\.[0-9]*(?:[eE][+-]?[0-9]+)?|[eE][+-]?[0-9]+))(?P<glued>[A-Za-z_.])?
  | (?P<INT>[0-9]+)(?P<glued_int>[A-Za-z_.])?
  | (?P<NAME>[A-Za-z][A-Za-z0-9_-]*)
  | (?P<punct>[:*+-])
    """,
    re.VERBOSE,
)

_ALL = slice(None)
Token = tuple[str, str, int]  # (kind, text, offset); kind is a keyword, NAME, INT, ...


def read_pomdp(path: str | os.PathLike[str]) -> TabularPOMDP:
    """Read a ``.POMDP`` file; PomdpSyntaxError (file, line, column) when it is malformed.

    Args:
        path: the file.

    Returns:
        The model (rewards folded into ``R[a, s]``, reward form).
    """
    name = str(path)
    try:
        with open(path, "rb") as handle:
            if os.fstat(handle.fileno()).st_size > MAX_FILE_BYTES:
                raise PomdpSyntaxError(f"file too large (over {MAX_FILE_BYTES} bytes)", name)
            data = handle.read()
    except OSError as exc:
        raise PomdpSyntaxError(f"cannot read the file: {exc.strerror or exc}", name) from None
    # bytes that are not UTF-8 are kept (as lone surrogates): in a comment they are
    # skipped like any text, anywhere else they are an illegal character
    text = data.decode("utf-8", errors="surrogateescape")
    return parse_pomdp(text, source=name)


def parse_pomdp(text: str, source: str = "<string>") -> TabularPOMDP:
    """Parse the text of a ``.POMDP`` file.

    Args:
        text: the file's text.
        source: how error messages name it.

    Returns:
        The model (rewards folded into ``R[a, s]``, reward form).

    >>> m = parse_pomdp('''discount: 0.5 values: cost states: 2 actions: go
    ... observations: seen  T: go identity  O: * uniform  R: go : 1 : * : * 3''')
    >>> m.states, m.R.tolist(), m.start.tolist()
    (['s0', 's1'], [[0.0, -3.0]], [0.5, 0.5])
    """
    return _Parser(text, source).parse()


class _Parser:
    """One pass over the tokens of one file, filling the arrays as statements arrive."""

    def __init__(self, text: str, source: str) -> None:
        self.text = text
        self.source = source
        self.line_starts = [0] + [m.end() for m in re.finditer("\n", text)]
        self.header: list[str] = []
        self.tokens = self._scan()
        self.i = 0
        self.discount: float | None = None
        self.cost = False
        self.values_seen = False
        self.names: dict[str, list[str] | None] = {}
        self.counts: dict[str, int] = {}
        self.declared_at: dict[str, list[int]] = {}
        self.maps: dict[str, dict[str, int]] = {}

    # -- scanning ------------------------------------------------------------------

    def _scan(self) -> list[Token]:
        """Split the text into tokens, keeping the leading comment block as the header."""
        tokens: list[Token] = []
        text = self.text
        pos, end = 0, len(text)
        match = _TOKEN.match
        while pos < end:
            m = match(text, pos)
            if m is None:
                char = text[pos]
                hint = " (numbers need a leading digit, e.g. 0.5)" if char == "." else ""
                shown = (
                    f"byte 0x{ord(char) - 0xDC00:02x}"
                    if "\udc80" <= char <= "\udcff"
                    else repr(char)
                )
                self._fail(f"illegal character {shown} in input{hint}", pos)
            assert m is not None  # _fail raised otherwise
            kind = m.lastgroup
            if m.group("glued") or m.group("glued_int"):
                run = re.match(r"[A-Za-z0-9_.-]*", text[m.start() :])
                assert run is not None
                self._fail(
                    f"{run.group()[:40]!r} is neither a number nor a name "
                    "(names start with a letter)",
                    pos,
                )
            if kind in ("glued", "glued_int"):
                kind = "FLOAT" if m.group("FLOAT") else "INT"
            if kind == "comment":
                if not tokens:
                    body = m.group()[1:]
                    body = body.encode("utf-8", "surrogateescape").decode("utf-8", "replace")
                    self.header.append(body[1:] if body.startswith(" ") else body)
            elif kind == "NAME":
                word = m.group()
                tokens.append((word if word in _KEYWORDS else "NAME", word, pos))
            elif kind == "punct":
                tokens.append((m.group(), m.group(), pos))
            elif kind != "ws":
                tokens.append((str(kind), m.group(), pos))
            pos = m.end()
        tokens.append(("EOF", "end of file", len(text)))
        return tokens

    def _where(self, pos: int) -> tuple[int, int]:
        """1-based line and column of a text offset."""
        line = bisect.bisect_right(self.line_starts, pos)
        return line, pos - self.line_starts[line - 1] + 1

    def _fail(self, message: str, pos: int) -> None:
        """Raise a PomdpSyntaxError at a text offset."""
        line, column = self._where(pos)
        raise PomdpSyntaxError(message, self.source, line, column)

    # -- token helpers -------------------------------------------------------------

    @property
    def tok(self) -> Token:
        """The current token."""
        return self.tokens[self.i]

    def _expect(self, kind: str, what: str) -> Token:
        """Consume a token of ``kind`` or fail saying what was expected."""
        tok = self.tok
        if tok[0] != kind:
            self._unexpected(what)
        self.i += 1
        return tok

    def _unexpected(self, what: str) -> None:
        """Fail at the current token: expected ``what``, found it."""
        kind, text, pos = self.tok
        found = "end of file" if kind == "EOF" else repr(text)
        self._fail(f"syntax error: expected {what}, found {found}", pos)

    # -- the file ------------------------------------------------------------------

    def parse(self) -> TabularPOMDP:
        """file := preamble [start] entry*; then the probability checks."""
        self._preamble()
        n_s, n_a, n_z = self.counts["states"], self.counts["actions"], self.counts["observations"]
        entries = table_entries(n_s, n_a, n_z)
        if entries > MAX_ENTRIES:
            self._fail(
                f"model too large: {n_s} states, {n_a} actions, {n_z} observations need "
                f"{entries:.3g} table entries (at most {MAX_ENTRIES})",
                self.tok[2],
            )
        self.T = np.zeros((n_a, n_s, n_s))
        self.O = np.zeros((n_a, n_s, n_z))
        self.T_line = np.full((n_a, n_s), -1, dtype=np.int64)
        self.O_line = np.full((n_a, n_s), -1, dtype=np.int64)
        self.R_scalar = np.zeros((n_a, n_s))  # the last whole-cell reward of (a, s)
        self.R_scalar_at = np.full((n_a, n_s), -1, dtype=np.int64)  # its entry's number
        self.R_split: list[tuple[int | slice, int | slice, int | slice, int | slice, Any]] = []
        self.start = np.full(n_s, 1.0 / n_s)
        if self.tok[0] == "start":
            self._start()
        while self.tok[0] != "EOF":
            kind = self.tok[0]
            if kind == "T":
                self._transition()
            elif kind == "O":
                self._observation()
            elif kind == "R":
                self._reward()
            elif kind in _PREAMBLE or kind == "start":
                self._fail(
                    f"syntax error: {kind!r} must come before the T:, O: and R: entries",
                    self.tok[2],
                )
            else:
                self._unexpected("'T:', 'O:' or 'R:'")
        self._check_rows("T", self.T, self.T_line, "state")
        self._check_rows("O", self.O, self.O_line, "end state")
        R = self._expected_rewards()
        names = {
            kind: self.names[kind] or [f"{kind[0]}{k}" for k in range(self.counts[kind])]
            for kind in ("states", "actions", "observations")
        }
        return TabularPOMDP(
            names["states"],
            names["actions"],
            names["observations"],
            self.T,
            self.O,
            0.0 - R if self.cost else R,
            float(self.discount or 0.0),
            self.start,
            header=self.header,
        )

    def _preamble(self) -> None:
        """discount, values and the three declarations, in any order, before anything else."""
        while self.tok[0] in _PREAMBLE:
            kind, _, pos = self.tok
            self.i += 1
            self._expect(":", f"':' after {kind!r}")
            if kind == "discount":
                value, vpos = self._prob("a discount factor", check=False)
                if not 0.0 <= value <= 1.0:
                    self._fail(f"bad discount factor {value!r}: valid range is 0 to 1", vpos)
                self.discount = value
            elif kind == "values":
                if self.tok[0] not in ("reward", "cost"):
                    self._unexpected("'reward' or 'cost' after 'values:'")
                self.cost = self.tok[0] == "cost"
                self.values_seen = True
                self.i += 1
            else:
                if kind in self.counts:
                    self._fail(f"{kind!r} is declared twice", pos)
                self._declaration(kind)
        missing = [
            k
            for k in _PREAMBLE
            if (k == "discount" and self.discount is None)
            or (k == "values" and not self.values_seen)
            or (k not in ("discount", "values") and k not in self.counts)
        ]
        if missing:
            what = ", ".join(f"'{k}:'" for k in missing)
            self._fail(
                f"missing {what} before the first entry",
                self.tok[2] if self.tok[0] != "EOF" or self.text.strip() else 0,
            )

    def _declaration(self, kind: str) -> None:
        """states/actions/observations: a count or a list of distinct names."""
        if self.tok[0] == "INT":
            text = self.tok[1]
            count = int(text) if len(text) <= _MAX_DIGITS else MAX_COUNT + 1
            if not 1 <= count <= MAX_COUNT:
                self._fail(
                    f"the number of {kind} must be 1 to {MAX_COUNT}, not {text[:40]}", self.tok[2]
                )
            self.counts[kind] = count
            self.names[kind] = None
            self.declared_at[kind] = [self.tok[2]] * count
            self.i += 1
            kind2, text, pos = self.tok
            if kind2 == "NAME":
                glued = pos == self.tokens[self.i - 1][2] + len(self.tokens[self.i - 1][1])
                start = self.tokens[self.i - 1][2]
                if glued:
                    self._fail(
                        f"syntax error: a name must start with a letter, not "
                        f"{self.tokens[self.i - 1][1] + text!r}",
                        start,
                    )
                self._unexpected(f"a count or a list of {kind}, not both")
            return
        if self.tok[0] != "NAME":
            self._unexpected(f"a number or names of {kind}")
        names: list[str] = []
        where: list[int] = []
        seen: set[str] = set()
        while self.tok[0] == "NAME":
            if len(names) == MAX_COUNT:
                self._fail(f"too many {kind[:-1]} names (at most {MAX_COUNT})", self.tok[2])
            name = self.tok[1]
            if name in seen:
                self._fail(f"{kind[:-1]} name {name!r} appears twice", self.tok[2])
            seen.add(name)
            names.append(name)
            where.append(self.tok[2])
            self.i += 1
        self.counts[kind] = len(names)
        self.names[kind] = names
        self.declared_at[kind] = where

    # -- references and numbers ---------------------------------------------------

    def _ref(self, kind: str, wildcard: bool = True) -> int | slice:
        """A state/action/observation: ``*``, a 0-based index or a declared name."""
        tk, text, pos = self.tok
        singular = kind[:-1]
        if tk == "*" and wildcard:
            self.i += 1
            return _ALL
        if tk == "INT":
            index = int(text) if len(text) <= _MAX_DIGITS else self.counts[kind]
            if index >= self.counts[kind]:
                self._fail(
                    f"{singular} index {text[:40]} is out of range "
                    f"(there are {self.counts[kind]} {kind})",
                    pos,
                )
            self.i += 1
            return index
        if tk == "NAME":
            names = self.names[kind]
            if names is None:
                self._fail(
                    f"no {singular} with name {text!r} ({kind} were given as a "
                    "count, so refer to them by index)",
                    pos,
                )
            try:
                index = self._index(kind, text)
            except KeyError:
                self._fail(f"no {singular} with name {text!r}", pos)
            self.i += 1
            return index
        self._unexpected(
            f"a{'n' if singular[0] in 'ao' else ''} {singular}{' or *' if wildcard else ''}"
        )
        raise AssertionError  # unreachable

    def _index(self, kind: str, name: str) -> int:
        """Position of a declared name (KeyError when undeclared), via a map built once."""
        if kind not in self.maps:
            self.maps[kind] = {n: k for k, n in enumerate(self.names[kind] or [])}
        return self.maps[kind][name]

    def _signed_at(self, i: int) -> tuple[float, int, str, int] | None:
        """The number starting at token ``i`` (a sign may stand before it, apart by white
        space only): (value, offset, its text, the token after it); None when there is
        none. A number that is not finite or too long is refused at its place."""
        tokens = self.tokens
        sign = 1.0
        pos = tokens[i][2]
        shown = ""
        if tokens[i][0] in ("+", "-"):
            after = tokens[i + 1]
            gap = self.text[pos + 1 : after[2]]
            if after[0] not in ("INT", "FLOAT") or gap.strip():
                return None
            sign = -1.0 if tokens[i][0] == "-" else 1.0
            shown = tokens[i][0] + gap
            i += 1
        kind, text, _ = tokens[i]
        if kind not in ("INT", "FLOAT"):
            return None
        shown += text
        if len(shown) - sum(c.isspace() for c in shown) > _MAX_NUMBER_LENGTH:
            self._fail(f"number too long ({len(shown)} characters)", pos)
        value = float(text)
        if not math.isfinite(value):
            self._fail(f"number {shown.strip()[:40]} is out of range", pos)
        if value < _SMALLEST_NORMAL:
            value = 0.0  # an underflow: as good as zero
        return sign * value, pos, shown, i + 1

    def _prob(self, what: str = "a probability", check: bool = True) -> tuple[float, int]:
        """A number in [0, 1] (``check``: a probability; else the discount, checked by
        the caller); a sign may stand before it."""
        got = self._signed_at(self.i)
        if got is None:
            self._unexpected(what)
        assert got is not None
        value, pos, shown, self.i = got
        if check and not 0.0 <= value <= 1.0:
            self._fail(f"bad probability {shown.strip()}: must be between 0 and 1", pos)
        return value, pos

    def _probs(self, count: int, what: str) -> tuple[np.ndarray, int]:
        """Exactly ``count`` probabilities, each in [0, 1]."""
        pos0 = self.tok[2]
        values: list[float] = []
        while (got := self._signed_at(self.i)) is not None:
            value, pos, shown, after = got
            if not 0.0 <= value <= 1.0:
                self._fail(f"bad probability {shown.strip()}: must be between 0 and 1", pos)
            if len(values) == count:
                self._fail(f"too many numbers: {what} needs {count}", pos)
            values.append(value)
            self.i = after
        if len(values) < count:
            if not values:
                self._unexpected(f"{what} ({count} probabilities)")
            self._fail(f"too few numbers: {what} needs {count}, found {len(values)}", self.tok[2])
        return np.array(values), pos0

    def _number(self) -> float:
        """A number with an optional sign (the sign may stand apart, as in the original)."""
        got = self._signed_at(self.i)
        if got is None:
            self._unexpected("a number")
        assert got is not None
        self.i = got[3]
        return got[0]

    def _numbers(self, count: int, what: str) -> np.ndarray:
        """Exactly ``count`` signed numbers."""
        values: list[float] = []
        while (got := self._signed_at(self.i)) is not None:
            if len(values) == count:
                self._fail(f"too many numbers: {what} needs {count}", got[1])
            values.append(got[0])
            self.i = got[3]
        if len(values) < count:
            if not values:
                self._unexpected(f"{what} ({count} numbers)")
            self._fail(f"too few numbers: {what} needs {count}, found {len(values)}", self.tok[2])
        return np.array(values)

    # -- start ---------------------------------------------------------------------

    def _start(self) -> None:
        """start: vector | uniform | a state name; start include/exclude: states."""
        pos = self.tok[2]
        self.i += 1
        n_s = self.counts["states"]
        if self.tok[0] in ("include", "exclude"):
            exclude = self.tok[0] == "exclude"
            self.i += 1
            self._expect(":", f"':' after 'start {'exclude' if exclude else 'include'}'")
            chosen = np.zeros(n_s, dtype=bool)
            if self.tok[0] not in ("INT", "NAME"):
                self._unexpected("a state")
            while self.tok[0] in ("INT", "NAME"):
                chosen[self._ref("states", wildcard=False)] = True
            if exclude:
                chosen = ~chosen
            if not chosen.any():
                self._fail("'start exclude:' leaves no state", pos)
            self.start = np.where(chosen, 1.0 / int(chosen.sum()), 0.0)
            return
        self._expect(":", "':' after 'start'")
        tk = self.tok[0]
        if tk == "uniform":
            self.i += 1
            return
        if tk == "NAME":
            index = self._ref("states", wildcard=False)
            self.start = np.zeros(n_s)
            self.start[index] = 1.0
            return
        values, vpos = self._probs(n_s, "the start belief")
        if abs(values.sum() - 1.0) > PROB_TOLERANCE:
            self._fail(
                f"the start belief sums to {values.sum():.6f}, not 1 (within {PROB_TOLERANCE:g})",
                vpos,
            )
        self.start = values

    # -- T, O, R -------------------------------------------------------------------

    def _transition(self) -> None:
        """T: a [: s [: s' p | row]] | matrix."""
        pos = self.tok[2]
        self.i += 1
        self._expect(":", "':' after 'T'")
        a = self._ref("actions")
        n_s = self.counts["states"]
        if self.tok[0] == ":":
            self.i += 1
            s = self._ref("states")
            if self.tok[0] == ":":
                self.i += 1
                sp = self._ref("states")
                value, _ = self._prob()
                self.T[a, s, sp] = value
            elif self.tok[0] == "uniform":
                self.i += 1
                self.T[a, s, :] = 1.0 / n_s
            elif self.tok[0] in ("reset", "identity"):
                self._fail(
                    f"T: {self.tok[0]!r} is not allowed for a single row "
                    f"(only 'uniform' or {n_s} probabilities)",
                    self.tok[2],
                )
            else:
                self.T[a, s, :] = self._probs(n_s, "a T row")[0]
            self.T_line[a, s] = pos
            return
        if self.tok[0] == "uniform":
            self.i += 1
            self.T[a] = 1.0 / n_s
        elif self.tok[0] == "identity":
            self.i += 1
            self.T[a] = np.eye(n_s)
        elif self._signed_at(self.i) is not None:
            self.T[a] = self._probs(n_s * n_s, "a T matrix")[0].reshape(n_s, n_s)
        elif self.tok[0] == "reset":
            self._fail("T: 'reset' is not supported", self.tok[2])
        else:
            self._unexpected("':', 'uniform', 'identity' or a matrix after 'T: action'")
        self.T_line[a, :] = pos

    def _observation(self) -> None:
        """O: a [: s' [: z p | row]] | matrix."""
        pos = self.tok[2]
        self.i += 1
        self._expect(":", "':' after 'O'")
        a = self._ref("actions")
        n_s, n_z = self.counts["states"], self.counts["observations"]
        if self.tok[0] == ":":
            self.i += 1
            sp = self._ref("states")
            if self.tok[0] == ":":
                self.i += 1
                z = self._ref("observations")
                value, _ = self._prob()
                self.O[a, sp, z] = value
            elif self.tok[0] == "uniform":
                self.i += 1
                self.O[a, sp, :] = 1.0 / n_z
            else:
                self.O[a, sp, :] = self._probs(n_z, "an O row")[0]
            self.O_line[a, sp] = pos
            return
        if self.tok[0] == "uniform":
            self.i += 1
            self.O[a] = 1.0 / n_z
        elif self._signed_at(self.i) is not None:
            self.O[a] = self._probs(n_s * n_z, "an O matrix")[0].reshape(n_s, n_z)
        else:
            self._unexpected("':', 'uniform' or a matrix after 'O: action'")
        self.O_line[a, :] = pos

    def _reward(self) -> None:
        """R: a : s [: s' [: z v | row of |Z|]] | matrix of |S| x |Z|."""
        self.i += 1
        self._expect(":", "':' after 'R'")
        a = self._ref("actions")
        self._expect(":", "':' and a start state after 'R: action'")
        s = self._ref("states")
        n_s, n_z = self.counts["states"], self.counts["observations"]
        if self.tok[0] != ":":
            matrix = self._numbers(n_s * n_z, "an R matrix").reshape(n_s, n_z)
            self._set_reward(a, s, _ALL, _ALL, matrix)
            return
        self.i += 1
        sp = self._ref("states")
        if self.tok[0] == ":":
            self.i += 1
            z = self._ref("observations")
            self._set_reward(a, s, sp, z, self._number())
        else:
            self._set_reward(a, s, sp, _ALL, self._numbers(n_z, "an R row"))

    def _set_reward(
        self,
        a: int | slice,
        s: int | slice,
        sp: int | slice,
        z: int | slice,
        value: float | np.ndarray,
    ) -> None:
        """Record r(a, s, s', z). A whole-cell scalar (``R: a : s : * : * v``, what this
        package writes) goes into `R_scalar`; any other entry is kept as written, in
        order, and applied per cell at the end: memory grows with the file, never with
        |S|² |Z|."""
        if sp == _ALL and z == _ALL and np.ndim(value) == 0:
            self.R_scalar[a, s] = value
            self.R_scalar_at[a, s] = len(self.R_split)
            return
        self.R_split.append((a, s, sp, z, value))

    def _expected_rewards(self) -> np.ndarray:
        """R[a, s] = sum_{s', z} T O r, as the original computes it.

        A whole-cell reward v becomes v times the row's probability mass (which the 1e-5
        tolerance lets differ from 1); a mass within 1e-12 of 1 leaves v exactly as
        written, so files written by this package read back exactly. A cell with entries
        for single end states or observations after its last whole-cell reward is summed
        over the end states it can reach (a table of those rows x |Z|).
        """
        mass = np.einsum("ast,at->as", self.T, self.O.sum(axis=2))
        R = self.R_scalar * np.where(np.abs(mass - 1.0) <= 1e-12, 1.0, mass)
        cells: dict[tuple[int, int], list[int]] = {}
        n_a, n_s = R.shape
        for k, (a, s, _, _, _) in enumerate(self.R_split):
            if isinstance(a, int) and isinstance(s, int):  # one cell: no mask needed
                if self.R_scalar_at[a, s] <= k:
                    cells.setdefault((a, s), []).append(k)
                continue
            chosen = np.zeros((n_a, n_s), dtype=bool)
            chosen[a, s] = True
            chosen &= self.R_scalar_at <= k  # no later whole-cell reward overrides it
            for ai, si in zip(*np.nonzero(chosen), strict=True):
                cells.setdefault((int(ai), int(si)), []).append(k)
        for (a, s), entries in cells.items():
            reach = np.flatnonzero(self.T[a, s])
            table = np.full((len(reach), self.counts["observations"]), self.R_scalar[a, s])
            for k in entries:
                _, _, sp, z, value = self.R_split[k]
                rows = np.arange(len(reach)) if sp == _ALL else np.flatnonzero(reach == sp)
                if np.ndim(value) == 2:  # a matrix: its rows are the end states
                    table[rows] = value[reach[rows]]
                else:
                    table[rows[:, None], np.arange(table.shape[1])[z]] = value
            R[a, s] = float(self.T[a, s, reach] @ (self.O[a, reach] * table).sum(axis=1))
        return R

    # -- checks --------------------------------------------------------------------

    def _check_rows(self, label: str, array: np.ndarray, where: np.ndarray, row: str) -> None:
        """Every row of T (or O) must sum to 1 within 1e-5, like the original requires."""
        sums = array.sum(axis=2)
        bad = np.argwhere(np.abs(sums - 1.0) > PROB_TOLERANCE)
        if len(bad) == 0:
            return
        a, s = (int(v) for v in bad[0])
        names = {
            k: self.names[k] or [str(j) for j in range(self.counts[k])]
            for k in ("actions", "states")
        }
        more = f" ({len(bad) - 1} more rows are bad)" if len(bad) > 1 else ""
        if where[a, s] >= 0:
            pos, how = int(where[a, s]), "last set here"
        else:
            pos, how = self.declared_at["actions"][a], "no entry sets it"
        self._fail(
            f"bad probability sum for {label}: action={names['actions'][a]}, "
            f"{row}={names['states'][s]} sums to {sums[a, s]:.5f}, not 1 "
            f"(within {PROB_TOLERANCE:g}; {how}){more}",
            pos,
        )


def table_entries(states: int, actions: int, observations: int) -> int:
    """The table entries a model needs, |A||S|² + |A||S||Z| + |S||Z| (T, O and a work
    table of |S| x |Z|), the quantity `MAX_ENTRIES` bounds here and in the solver."""
    return actions * states * states + actions * states * observations + states * observations


def _hits(selector: int | slice, index: int) -> bool:
    """Whether a reference (an index or ``*``) covers ``index``."""
    return isinstance(selector, slice) or selector == index
