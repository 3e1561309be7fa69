"""What pykb's sugar asks, as pure functions: how ``kb[key]`` and ``item in kb`` are read, and
how a find's rows are keyed. The sync client sends the questions (:class:`Query`).

pykb (KnowledgeCore's Python client) reads ``kb[key]`` so:

* a text of three terms is one pattern; ``*`` is an anonymous variable. With variables, the
  answer is the find's rows; without, the patterns if they hold, else ``[]``;
* any other text is a lookup by id or label; the answer is the ids found;
* a list of patterns is one find over all of them (a list of one item is read as that item);
* in a key of several items, a last item that is a list names the models (``"default"`` is the
  robot's model, ``"all"`` every model): the answers of each model, one after the other.

Row keys are KnowledgeCore's: the variable names without ``?``; when every variable is
anonymous (``*``, or a name starting ``?__``), ``var1``, ``var2``, ... in order of first
appearance; otherwise the anonymous ones are left out.

``item in kb``: a text of three terms holds (inferences included; ``*`` matches anything), or
another text is the id or label of something. A list of statements (not pykb's) holds as a whole.

Terms are split as statements are written, quotes kept: ``'?x hasColor "white"'`` has three
terms and its last is a literal (pykb splits with ``shlex``, which drops the quotes and makes
it the name ``white``).
"""

from __future__ import annotations

import enum
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

from clients._protocol import MYSELF
from clients.types import Binding

#: KnowledgeCore's name for the robot's model, in a key's list of models
DEFAULT_MODEL: Final = "default"
#: every model, in a key's list of models
ALL_MODELS: Final = "all"
#: how an anonymous variable's name starts (without the ``?``)
ANONYMOUS_PREFIX: Final = "__"

_TERM: Final = re.compile(
    r"""(?:\"\"\"[\s\S]*?\"\"\"|'''[\s\S]*?'''|"(?:[^"\\\n]|\\.)*"|'(?:[^'\\\n]|\\.)*'"""
    r"""|<[^<>\s]*>|[^\s"'<])+|(?P<bad>\S)"""
)


class Ask(enum.Enum):
    """What a key asks the server."""

    #: a find: rows keyed by variable
    FIND = "find"
    #: whether statements hold: the statements if they do, else ``[]``
    HOLDS = "holds"
    #: a lookup by id or label: the ids found
    LOOKUP = "lookup"


@dataclass(frozen=True, slots=True)
class Query:
    """One question of the sugar."""

    ask: Ask
    #: FIND and HOLDS: the patterns, each ``*`` named ``?__1``, ``?__2``, ...
    patterns: tuple[str, ...] = ()
    #: FIND: the variables asked for (without ``?``)
    variables: tuple[str, ...] = ()
    #: FIND: every variable is anonymous, so the rows' keys are ``var1``, ``var2``, ...
    numbered: bool = False
    #: LOOKUP: the id or label
    term: str = ""
    #: the models named in the key (``None``: the client's own)
    models: tuple[str, ...] | None = None


def terms(text: str) -> list[str] | None:
    """The terms of a statement as written (quoted literals and ``<iri>`` whole); ``None``
    when a quote or an ``<`` is not closed (then it is no statement)."""
    found: list[str] = []
    for match in _TERM.finditer(text):
        if match.group("bad") is not None:
            return None
        found.append(match.group(0))
    return found


def _is_statement(text: str) -> bool:
    split = terms(text)
    return split is not None and len(split) == 3


def _is_anonymous(variable: str) -> bool:
    return variable.startswith(ANONYMOUS_PREFIX)


def _find(patterns: Sequence[str], models: tuple[str, ...] | None) -> Query:
    named: list[str] = []
    stars = 0
    variables: dict[str, None] = {}
    for pattern in patterns:
        split = terms(pattern)
        if split is None or len(split) != 3:
            named.append(pattern)  # the server names what is wrong with it
            continue
        for i, written in enumerate(split):
            term = written
            if term == "*":
                stars += 1
                split[i] = term = f"?{ANONYMOUS_PREFIX}{stars}"
            if term.startswith("?"):
                variables.setdefault(term[1:], None)
        named.append(" ".join(split))
    if not variables:
        return Query(Ask.HOLDS, patterns=tuple(named), models=models)
    chosen = [v for v in variables if not _is_anonymous(v)]
    if chosen:
        return Query(Ask.FIND, patterns=tuple(named), variables=tuple(chosen), models=models)
    return Query(
        Ask.FIND, patterns=tuple(named), variables=tuple(variables), numbered=True, models=models
    )


#: what ``kb[...]`` takes: a text, or a sequence of patterns with perhaps a list of models last
Key = str | Sequence[str | Sequence[str]]


def query(key: Key) -> Query:
    """What ``kb[key]`` asks (see the module's docstring)."""
    models: tuple[str, ...] | None = None
    items: Sequence[str | Sequence[str]]
    if isinstance(key, str):
        items = [key]
    else:
        items = list(key)
        last = items[-1] if items else None
        if len(items) > 1 and last is not None and not isinstance(last, str):
            models = tuple(_texts(last, "model names"))
            items = items[:-1]
    patterns = _texts(items, "patterns")
    if not patterns:
        raise ValueError("kb[...] needs a pattern, patterns, or an id or label to look up")
    if len(patterns) == 1 and not _is_statement(patterns[0]):
        return Query(Ask.LOOKUP, term=patterns[0], models=models)
    return _find(patterns, models)


def contains(item: object) -> Query | None:
    """What ``item in kb`` asks; ``None`` for what cannot be in a knowledge base."""
    if isinstance(item, str):
        if _is_statement(item):
            return Query(Ask.HOLDS, patterns=(item,))
        return Query(Ask.LOOKUP, term=item)
    if isinstance(item, list | tuple) and item and all(isinstance(s, str) for s in item):
        return Query(Ask.HOLDS, patterns=tuple(item))
    return None


def rows(question: Query, found: list[Binding]) -> list[Binding]:
    """A find's rows keyed as KnowledgeCore keys them."""
    if not question.numbered:
        return found
    keys = {v: f"var{i}" for i, v in enumerate(question.variables, start=1)}
    return [{keys.get(k, k): value for k, value in row.items()} for row in found]


def model_names(question: Query, own: str, every: Sequence[str] | None) -> list[str]:
    """The models a question runs on: the client's own, or those its key names (``default``
    the robot's, ``all`` each of ``every``), each once."""
    if question.models is None or not question.models:
        return [own]
    if ALL_MODELS in question.models:
        if every is None:
            raise ValueError("the models of 'all' are needed")
        return list(every)
    return list(dict.fromkeys(MYSELF if m == DEFAULT_MODEL else m for m in question.models))


def _texts(items: object, what: str) -> list[str]:
    if isinstance(items, str) or not isinstance(items, Sequence):
        raise TypeError(f"kb[...]: {what} must be a list of strings, not {items!r}")
    for item in items:
        if not isinstance(item, str):
            raise TypeError(f"kb[...]: {what} must be strings, not {type(item).__name__}")
    return list(items)
