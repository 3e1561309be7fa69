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

- the text inside strings, IRIs and comments is skipped. The only ambiguity of SPARQL's lexis is
  ``<``: an IRI or the less-than operator. A wrong guess would desynchronise the scan from the
  parser (``FILTER(?a<'x>')SERVICE<u>{}#'`` holds a string for one reading and a ``SERVICE``
  clause for the other), so the scan follows *every* reading at once: at each ``<``, at each
  string that could be long or short, at each comment that could end at ``\\r`` or ``\\n``, it
  goes on from each possible end. A position is visited once, so the scan stays linear;
- oxigraph's parser does not need a boundary after a keyword (``{}SERVICE<u>{}``,
  ``?o.SERVICE<u>{}``, ``"x"SERVICE<u>{}`` and ``1SERVICE<u>{}`` all parse as ``SERVICE``), so
  the word is refused wherever it starts in code, in any case, whatever follows it;
- but not inside a variable (``?service``: a variable name is read greedily) or the local part of
  a prefixed name or blank node (``schema:Service``, ``ex:a-service``, ``_:service1``), which are
  read greedily too.

The price of being conservative: a prefix named ``service:`` (or any word ``service...`` outside
names, strings and IRIs) makes a query refused, with a message that says so.
"""

from __future__ import annotations

import bisect
import enum
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Final

from oro_server.exceptions import BadRequest
from oro_server.types import Term, Triple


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

#: where the scan has to decide something: a possible IRI, string, comment, or the keyword
_INTERESTING: Final = re.compile(r"""[<#'"]|service""", re.IGNORECASE)
_IRI: Final = re.compile(r"""<(?:[^<>"{}|^`\\\x00-\x20]|\\u[0-9A-Fa-f]{4}|\\U[0-9A-Fa-f]{8})*>""")
_LONG_STRINGS: Final = {
    "'": re.compile(r"'''(?:[^\\]|\\.)*?'''", re.DOTALL),
    '"': re.compile(r'"""(?:[^\\]|\\.)*?"""', re.DOTALL),
}
_SHORT_STRINGS: Final = {
    "'": re.compile(r"'(?:[^'\\\n\r]|\\.)*'"),
    '"': re.compile(r'"(?:[^"\\\n\r]|\\.)*"'),
}
#: the characters of variables, prefixed names and blank node labels that are read greedily
_NAME_RUN: Final = re.compile(r"[A-Za-z0-9_\-.:?$]*\Z")
_VARIABLE_TAIL: Final = re.compile(r"[?$][A-Za-z0-9_]*\Z")
_LOCAL_TAIL: Final = re.compile(r":(?:[A-Za-z0-9_][A-Za-z0-9_\-.]*)?\Z")
#: how far back the name context of a word is looked for (a longer name: refused, conservative)
_MAX_NAME_CONTEXT: Final = 256


def service_position(query: str) -> int | None:
    """Where the first ``SERVICE`` keyword may be, as an index; ``None`` if there is none."""
    ends = _line_ends(query)
    todo = [0]
    seen = {0}

    def go(pos: int) -> None:
        if pos not in seen:
            seen.add(pos)
            todo.append(pos)

    while todo:
        found = _INTERESTING.search(query, todo.pop())
        if found is None:
            continue
        pos, char = found.start(), query[found.start()]
        if char == "<":
            go(pos + 1)  # the less-than operator
            iri = _IRI.match(query, pos)
            if iri is not None:
                go(iri.end())
        elif char == "#":
            # a comment ends at the end of the line: at a \r or at a \n, be it either
            i = bisect.bisect_right(ends, pos)
            go(ends[i] if i < len(ends) else len(query))
            newline = query.find("\n", pos)
            go(newline if newline >= 0 else len(query))
        elif char in "'\"":
            matched = False
            for strings in (_LONG_STRINGS, _SHORT_STRINGS):
                string = strings[char].match(query, pos)
                if string is not None:
                    go(string.end())
                    matched = True
            if not matched:  # the parser fails here: no token starts with a lone quote
                continue
        else:
            if not _inside_name(query, pos):
                return pos
            go(found.end())
    return None


def _line_ends(query: str) -> list[int]:
    """The positions of every ``\\r`` and ``\\n`` (a comment ends at the first one)."""
    return [m.start() for m in re.finditer(r"[\r\n]", query)]


def _inside_name(query: str, pos: int) -> bool:
    """Whether the word at ``pos`` is read as part of a variable, a prefixed name's local part
    or a blank node label (all read greedily), rather than as a keyword."""
    before = query[max(0, pos - _MAX_NAME_CONTEXT) : pos]
    run = _NAME_RUN.search(before)
    context = run.group() if run is not None else ""
    return bool(_VARIABLE_TAIL.search(context) or _LOCAL_TAIL.search(context))


def check_query(query: str) -> QueryForm | None:
    """The query's form, once it is known to be a query the endpoint runs.

    Raises :class:`ReadOnlyEndpoint` for an update, :class:`ServiceRefused` for a query that
    may hold a ``SERVICE`` clause.
    """
    form = query_form(query)
    if form is QueryForm.UPDATE:
        raise ReadOnlyEndpoint(query=query)
    at = service_position(query)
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
        f"invalid SPARQL at line {line}, column {column}: {reason}"
        f"\n{pointer(query, line, column)}",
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
    "QueryForm",
    "ReadOnlyEndpoint",
    "ServiceRefused",
    "SparqlResult",
    "SparqlSyntaxError",
    "check_query",
    "line_column",
    "query_form",
    "service_position",
    "syntax_error",
]
