"""User SPARQL over one model: which form a query has, whether it may run, and its result.

The SPARQL endpoint is read-only and local. Two kinds of request are refused before the query
reaches the store:

- an update (``INSERT``, ``DELETE``, ``LOAD``, ...): models change through revisions only (and the
  store would refuse an update given as a query anyway, with a less helpful message);
- a query with a ``SERVICE`` clause: oxigraph would send the sub-query over HTTP to whatever
  address it names, from the server's machine.

pyoxigraph does not expose its SPARQL parser, so both are decided by a lexical scan.
:func:`query_form` reads the prologue (``BASE``, ``PREFIX``) and names the first keyword after it.
:func:`service_position` is conservative: it refuses every query in which the keyword could be
read as code. Its rules, and why they cannot miss a clause that oxigraph would run:

- the text of strings, IRIs and comments is skipped. SPARQL's lexis is ambiguous about ``<``:
  an IRI, the less-than operator (in an expression), or the start of ``<<``. A wrong guess would
  put the scan out of step with the parser (``FILTER(?a<'x>')SERVICE<u>{}#'`` holds a string
  for one reading and a ``SERVICE`` clause for the other), so the scan follows *every* reading
  at once: at each ``<``, at each string that could be long or short (``''''``), at each
  comment that could end at a ``\r`` or a ``\n``, it goes on from each possible end. A reading
  is a position and the brackets open there, each followed once (a reading whose brackets do
  not nest is not the parser's, and is dropped), so the scan stays linear in practice; past
  :data:`MAX_READINGS` the query is refused;
- oxigraph's parser needs no boundary around a keyword (``{}SERVICE<u>{}``, ``?o.SERVICE<u>{}``,
  ``"x"SERVICE<u>{}``, ``1SERVICE<u>{}`` and ``SERVICE:x{}`` all parse as ``SERVICE``), so the
  word is refused wherever it starts in code, in any case, whatever follows it;
- but not inside a variable (``?service``) or the local part of a prefixed name or blank node
  label (``schema:Service``, ``ex:a-service``, ``_:service1``, escapes such as ``ex:a\'``
  included), all read greedily by the parser; nor where the innermost open bracket is ``(``
  (an expression, a collection, a ``VALUES`` row: no graph pattern starts there without a
  ``{``).

The price of being conservative: a prefix spelt ``...service:`` or the word ``service`` anywhere
else in code refuses the query, with a message that says so. ``tests/api/test_sparql.py`` checks
the scan against pyoxigraph's parser (on mutated queries: whenever oxigraph would call a
service, the scan refuses the query).
"""

from __future__ import annotations

import bisect
import enum
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Final

from contracts.errors import BadRequest
from oro_server.settings import QueryLimits
from oro_server.types import NamedNode, Term, Triple


class QueryForm(enum.Enum):
    SELECT = "select"
    ASK = "ask"
    CONSTRUCT = "construct"
    DESCRIBE = "describe"
    #: an update request (refused)
    UPDATE = "update"

    @property
    def is_graph(self) -> bool:
        """Whether the result is RDF triples (CONSTRUCT, DESCRIBE) rather than solutions."""
        return self in (QueryForm.CONSTRUCT, QueryForm.DESCRIBE)


@dataclass(frozen=True, slots=True)
class SparqlResult:
    """What a query answered, materialised: solutions, a boolean or triples, by its form."""

    form: QueryForm
    #: SELECT: the projected variables (without ``?``) and the solutions (unbound ones absent)
    variables: tuple[str, ...] = ()
    rows: list[dict[str, Term]] = field(default_factory=list)
    #: ASK
    boolean: bool | None = None
    #: CONSTRUCT and DESCRIBE
    triples: list[Triple] = field(default_factory=list)


class ReadOnlyEndpoint(BadRequest):
    """A SPARQL update sent to the (read-only) SPARQL endpoint."""

    kind = "read_only"

    def __init__(self, message: str = "", **detail: object) -> None:
        super().__init__(
            message
            or "the SPARQL endpoint is read-only: updates are refused"
            " (change a model through POST /models/{model}/statements)",
            **detail,
        )


class ServiceRefused(BadRequest):
    """A query with a ``SERVICE`` clause (federated queries would make outbound requests)."""

    kind = "service_refused"


class UnknownGraph(BadRequest):
    """A ``default-graph-uri`` or ``named-graph-uri`` that names none of the model's graphs
    (``detail``: ``parameter``, ``graphs`` the unknown ones, ``known`` the model's)."""

    kind = "unknown_graph"


@dataclass(frozen=True, slots=True)
class Dataset:
    """The SPARQL 1.1 Protocol's dataset of a query, chosen among one model's graphs.

    A model's graphs (the store's names, :mod:`oro_server.store`): ``urn:oro:tbox`` (the
    ontology as loaded), ``urn:oro:tbox/inferred`` (its entailments), ``urn:oro:model/{model}``
    (the model's asserted facts) and ``urn:oro:model/{model}/inferred`` (what the reasoner
    derives in it). With neither list given, the default graph is the union of the four and
    ``GRAPH`` sees each of them. With either given, as the protocol says, the default graph is
    the union of ``default_graphs`` (empty if none) and ``GRAPH`` sees ``named_graphs`` only.
    """

    default_graphs: tuple[str, ...] = ()
    named_graphs: tuple[str, ...] = ()

    def select(self, graphs: Sequence[NamedNode]) -> tuple[list[NamedNode], list[NamedNode]]:
        """The default graphs and the named graphs, among the model's ``graphs``;
        :class:`UnknownGraph` for an IRI that is none of them."""
        if not self.default_graphs and not self.named_graphs:
            return list(graphs), list(graphs)
        known = {g.value: g for g in graphs}
        for parameter, given in (
            ("default-graph-uri", self.default_graphs),
            ("named-graph-uri", self.named_graphs),
        ):
            unknown = [iri for iri in given if iri not in known]
            if unknown:
                raise UnknownGraph(
                    f"{parameter} {', '.join(f'<{iri}>' for iri in unknown)} is not one of the"
                    f" model's graphs: {', '.join(f'<{iri}>' for iri in known)} (query another"
                    " model at its own endpoint)",
                    parameter=parameter,
                    graphs=unknown,
                    known=list(known),
                )
        return (
            [known[iri] for iri in dict.fromkeys(self.default_graphs)],
            [known[iri] for iri in dict.fromkeys(self.named_graphs)],
        )


class SparqlSyntaxError(BadRequest):
    """A query the SPARQL parser refuses, with where (line and column, from 1)."""

    kind = "sparql_syntax"


# --- the form ----------------------------------------------------------------------------------

_PROLOGUE_ITEM: Final = re.compile(
    r"""[\s\ufeff]+
      | \#[^\n\r]*
      | BASE \s* <[^<>]*>
      | PREFIX \s* [^\s:<]* : \s* <[^<>]*>
      | VERSION \s* (?: "[^"\n\r]*" | '[^'\n\r]*' )""",
    re.IGNORECASE | re.VERBOSE,
)
_KEYWORD: Final = re.compile(r"[A-Za-z]+")
_FORMS: Final = {
    "SELECT": QueryForm.SELECT,
    "ASK": QueryForm.ASK,
    "CONSTRUCT": QueryForm.CONSTRUCT,
    "DESCRIBE": QueryForm.DESCRIBE,
}
_UPDATE_KEYWORDS: Final = frozenset(
    {"INSERT", "DELETE", "LOAD", "CLEAR", "CREATE", "DROP", "COPY", "MOVE", "ADD", "WITH"}
)


def query_form(query: str) -> QueryForm | None:
    """The form of a query, from its first keyword after the prologue; ``None`` if it has none
    (the query does not parse: the parser will say why)."""
    pos = 0
    while (item := _PROLOGUE_ITEM.match(query, pos)) is not None and item.end() > pos:
        pos = item.end()
    keyword = _KEYWORD.match(query, pos)
    if keyword is None:
        return None
    word = keyword.group().upper()
    if word in _UPDATE_KEYWORDS:
        return QueryForm.UPDATE
    for name, form in _FORMS.items():
        # no boundary is needed after a keyword: ``SELECT*{...}``, ``ASK{...}``
        if word.startswith(name):
            return form
    return None


# --- SERVICE -----------------------------------------------------------------------------------

#: an escape or a percent-encoded byte in a prefixed name's local part
_PLX: Final = r"(?:%[0-9A-Fa-f]{2}|\\[_~.\-!$&'()*+,;=/?#@%])"
#: where the scan has to decide something: a possible IRI, string or comment, a bracket, a name
#: (read greedily by the parser: a word inside it is no keyword), or the keyword itself
_INTERESTING: Final = re.compile(
    r"""[<#'"(){}]"""
    r"|[?$][A-Za-z0-9_]*"  # a variable
    # the local part of a prefixed name (or a blank node label)
    r"|:(?:(?:[A-Za-z0-9_:]|" + _PLX + r")(?:[A-Za-z0-9_\-.:]|" + _PLX + r")*)?"
    r"|[-+*/|&!=^,;.>]"  # an operator or a separator
    r"|(?i:service)"
)
_IRI: Final = re.compile(r"""<(?:[^<>"{}|^`\\\x00-\x20]|\\u[0-9A-Fa-f]{4}|\\U[0-9A-Fa-f]{8})*>""")
_LONG_STRINGS: Final = {
    "'": re.compile(r"'''(?:[^\\]|\\.)*?'''", re.DOTALL),
    '"': re.compile(r'"""(?:[^\\]|\\.)*?"""', re.DOTALL),
}
_SHORT_STRINGS: Final = {
    "'": re.compile(r"'(?:[^'\\\n\r]|\\.)*'"),
    '"': re.compile(r'"(?:[^"\\\n\r]|\\.)*"'),
}
_MAYBE: Final = re.compile("service", re.IGNORECASE)
#: operators and separators: counted as tokens, then skipped
_OPERATORS: Final = frozenset("-+*/|&!=^,;.>")
_CLOSING: Final = {")": "(", "}": "{"}
#: the most readings the scan follows; a query needing more is refused (it would have to be
#: huge and contrived)
MAX_READINGS: Final = 2_000_000


class _Stacks:
    """Stacks of open brackets, interned as ints (``0`` is the empty stack)."""

    def __init__(self) -> None:
        self._ids: dict[tuple[int, str], int] = {}
        self._parent = [0]
        self._top = [""]
        self._depth = [0]

    def push(self, stack: int, bracket: str) -> int:
        key = (stack, bracket)
        found = self._ids.get(key)
        if found is None:
            found = self._ids[key] = len(self._top)
            self._parent.append(stack)
            self._top.append(bracket)
            self._depth.append(self._depth[stack] + 1)
        return found

    def pop(self, stack: int, bracket: str) -> int | None:
        """The stack under its top if the top is ``bracket``; ``None`` if it is not."""
        return self._parent[stack] if stack and self._top[stack] == bracket else None

    def top(self, stack: int) -> str:
        return self._top[stack]

    @property
    def deepest(self) -> int:
        """The most brackets open at once in any stack made so far."""
        return max(self._depth)


@dataclass(frozen=True, slots=True)
class QueryShape:
    """What the scan measured of a query, over every reading of it (so: upper bounds)."""

    #: its length, in characters
    chars: int
    #: the most brackets (``{`` and ``(``) open at once
    depth: int
    #: variables, names, IRIs, literals, brackets, operators and separators
    tokens: int
    #: the groups of its graph patterns and the separators (``.``, ``;``, ``,``) in them
    triple_patterns: int
    #: where the first ``SERVICE`` keyword may be, as an index; ``None`` if there is none
    service: int | None
    #: whether the scan went to the end (else the counts are lower bounds)
    complete: bool = True


class _Scan:
    """One scan of a query: every reading followed once (see the module's doc). A reading is
    where it is in code and which brackets are open there, packed in one int."""

    def __init__(self, query: str) -> None:
        self.query = query
        self.maybe = _MAYBE.search(query)
        self.line_ends = [m.start() for m in re.finditer(r"[\r\n]", query)]
        self.stacks = _Stacks()
        self.todo = [0]
        self.seen = {0}
        self.patterns = 0
        self.service: int | None = None

    def go(self, pos: int, stack: int) -> None:
        reading = stack << 32 | pos
        if reading not in self.seen:
            self.seen.add(reading)
            self.todo.append(reading)

    def run(self, *, to_service: bool, max_tokens: int) -> QueryShape:
        """With ``to_service``, stops at the first ``SERVICE`` found; past ``max_tokens``, stops
        (the rest of the shape is then partial: ``complete`` is false)."""
        complete = True
        while self.todo:
            if len(self.seen) > max_tokens:
                complete = False
                if self.service is None and self.maybe is not None:
                    self.service = self.maybe.start()
                break
            if self.step(self.todo.pop()) and to_service:
                complete = False
                break
        return QueryShape(
            len(self.query),
            self.stacks.deepest,
            len(self.seen),
            self.patterns,
            self.service,
            complete,
        )

    def step(self, reading: int) -> bool:
        """Follow one reading to its next token; whether that token may be ``SERVICE``."""
        query, stacks, go = self.query, self.stacks, self.go
        stack = reading >> 32
        found = _INTERESTING.search(query, reading & 0xFFFFFFFF)
        if found is None:
            return False
        pos, char = found.start(), query[found.start()]
        if char == "<":
            iri = _IRI.match(query, pos)
            if iri is not None:
                go(iri.end(), stack)
            if query.startswith("<<", pos):  # a triple term or reified triple
                go(pos + 2, stack)
            if stacks.top(stack) == "(":  # in an expression: maybe the less-than operator
                go(pos + 1, stack)
        elif char == "#":  # a comment: to the end of the line, be it a \r or a \n
            i = bisect.bisect_right(self.line_ends, pos)
            go(self.line_ends[i] if i < len(self.line_ends) else len(query), stack)
            newline = query.find("\n", pos)
            go(newline if newline >= 0 else len(query), stack)
        elif char in "'\"":  # long or short ('''' may be either)
            for strings in (_LONG_STRINGS, _SHORT_STRINGS):
                string = strings[char].match(query, pos)
                if string is not None:
                    go(string.end(), stack)
        elif char in "({":
            self.patterns += char == "{"
            go(pos + 1, stacks.push(stack, char))
        elif char in ")}":
            under = stacks.pop(stack, _CLOSING[char])
            if under is not None:  # else this reading is not the parser's: brackets nest
                go(pos + 1, under)
        elif char in _OPERATORS:
            self.patterns += char in ".;," and stacks.top(stack) == "{"
            go(pos + 1, stack)
        elif char in "?$:" or stacks.top(stack) == "(":
            # a name; or the word in an expression, where it is no keyword
            go(found.end(), stack)
        else:
            if self.service is None:
                self.service = pos
            go(found.end(), stack)
            return True
        return False


def service_position(query: str) -> int | None:
    """Where the first ``SERVICE`` keyword may be, as an index; ``None`` if there is none."""
    if _MAYBE.search(query) is None:
        return None
    return _Scan(query).run(to_service=True, max_tokens=MAX_READINGS).service


def measure(query: str, max_tokens: int = MAX_READINGS) -> QueryShape:
    """The query's shape: how long, how deep, how many tokens and triple patterns, and where a
    ``SERVICE`` keyword may be. Linear in the query's length in practice; the scan stops once
    it has counted more than ``max_tokens``."""
    return _Scan(query).run(to_service=False, max_tokens=max_tokens)


class QueryTooLarge(BadRequest):
    """A query past one of the :class:`~oro_server.settings.QueryLimits` (measured before it
    reaches the store's parser): ``detail`` names the limit, its value and what was measured."""

    kind = "query_too_large"

    def __init__(
        self, what: str, limit: str, maximum: int, measured: int, unit: str, *, more: bool = False
    ) -> None:
        super().__init__(
            f"{what} has {'at least ' if more else ''}{measured} {unit};"
            f" at most {maximum} are accepted (the {limit} limit)",
            limit=limit,
            maximum=maximum,
            measured=measured,
            unit=unit,
        )


def check_shape(shape: QueryShape, limits: QueryLimits, what: str = "the SPARQL query") -> None:
    """Raise :class:`QueryTooLarge` for the first limit the shape is past."""
    for limit, maximum, measured, unit in (
        ("sparql_max_chars", limits.sparql_max_chars, shape.chars, "characters"),
        ("sparql_max_depth", limits.sparql_max_depth, shape.depth, "brackets nested"),
        ("sparql_max_tokens", limits.sparql_max_tokens, shape.tokens, "tokens"),
        (
            "sparql_max_triple_patterns",
            limits.sparql_max_triple_patterns,
            shape.triple_patterns,
            "triple patterns",
        ),
    ):
        if measured > maximum:
            raise QueryTooLarge(what, limit, maximum, measured, unit, more=not shape.complete)


def check_limits(query: str, limits: QueryLimits, what: str = "the SPARQL query") -> QueryShape:
    """The query's shape, once it is within the limits (:class:`QueryTooLarge` if not). The
    length is checked before anything is scanned."""
    if len(query) > limits.sparql_max_chars:
        raise QueryTooLarge(
            what, "sparql_max_chars", limits.sparql_max_chars, len(query), "characters"
        )
    shape = measure(query, limits.sparql_max_tokens)
    check_shape(shape, limits, what)
    return shape


def check_query(query: str, limits: QueryLimits | None = None) -> QueryForm | None:
    """The query's form, once it is known to be a query the endpoint runs.

    Raises :class:`ReadOnlyEndpoint` for an update, :class:`QueryTooLarge` for a query past
    the limits (the defaults without ``limits``), :class:`ServiceRefused` for a query that may
    hold a ``SERVICE`` clause.
    """
    form = query_form(query)
    if form is QueryForm.UPDATE:
        raise ReadOnlyEndpoint(query=query)
    at = check_limits(query, limits or QueryLimits()).service
    if at is not None:
        line, column = line_column(query, at)
        raise ServiceRefused(
            f"SERVICE (federated queries) is refused, found at line {line}, column {column}: "
            "queries run over the model only (a prefix or word spelt 'service' outside names, "
            "strings and IRIs is read as the keyword)"
            f"\n{pointer(query, line, column)}",
            query=query,
            line=line,
            column=column,
        )
    return form


# --- syntax errors -----------------------------------------------------------------------------

_POSITION: Final = re.compile(r"error at (\d+):(\d+):\s*(.*)", re.DOTALL)


def syntax_error(query: str, message: str) -> SparqlSyntaxError | None:
    """The parser's message (``error at L:C: ...``) as an error naming the line and column;
    ``None`` if the message has no position."""
    found = _POSITION.search(message)
    if found is None:
        return None
    line, column, reason = int(found[1]), int(found[2]), found[3].strip()
    return SparqlSyntaxError(
        f"invalid SPARQL at line {line}, column {column}: {reason}\n{pointer(query, line, column)}",
        query=query,
        line=line,
        column=column,
        reason=reason,
    )


def line_column(text: str, index: int) -> tuple[int, int]:
    """The line and column (both from 1, in characters) of an index."""
    line = text.count("\n", 0, index) + 1
    start = text.rfind("\n", 0, index) + 1
    return line, index - start + 1


def pointer(text: str, line: int, column: int) -> str:
    """The line of the text and a caret under the column."""
    lines: Sequence[str] = text.split("\n")
    shown = lines[line - 1] if 0 < line <= len(lines) else ""
    return f"{shown}\n{' ' * (column - 1)}^"


__all__ = [
    "Dataset",
    "QueryForm",
    "QueryShape",
    "QueryTooLarge",
    "ReadOnlyEndpoint",
    "ServiceRefused",
    "SparqlResult",
    "SparqlSyntaxError",
    "UnknownGraph",
    "check_limits",
    "check_query",
    "check_shape",
    "line_column",
    "measure",
    "query_form",
    "service_position",
    "syntax_error",
]
