"""KnowledgeCore's methods over the ORO socket, each one a typed handler; :class:`Method`.

A :class:`Method` is a wire name's signature (what ``methods()`` lists, what the arguments bind
to: :mod:`api.oro_socket.arguments`), its handler and how its lines are read. The table of them
is :data:`api.oro_socket.table.METHODS`: only the names in it can be called; nothing is looked up
by name on an object.

Every handler runs on the server's event loop, on the same knowledge base as REST: a write is
one atomic revision of the core, its events (over both protocols) delivered before its reply.
A find or an exist is answered in memory within ``inline_query_budget_s`` (a find whose budget
went to waiting for a CPU is tried once more: :mod:`api.inline_budget`); past it, and for
SPARQL, the query runs in its own process with the server's query time limit, as over REST.
"""

from __future__ import annotations

import enum
import json
from collections.abc import Awaitable, Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

from api import terms
from api.inline_budget import within_budget
from api.oro_socket import events, framing, results, targets
from api.oro_socket.arguments import (
    ArgumentError,
    Arguments,
    Param,
    Signature,
    Values,
    json_lines,
)
from api.oro_socket.results import JSONValue
from api.oro_socket.session import Session
from api.rdf_formats import RESULT_FORMATS, serialize_result
from contracts.enums import LookupKind
from oro_server.exceptions import ParseError, QueryTimeout, UnknownTerm
from oro_server.grammar import parse_patterns, parse_term, pattern_variables
from oro_server.kb import KnowledgeBase
from oro_server.models import MYSELF, seed_facts
from oro_server.namespaces import V
from oro_server.sparql import query_form
from oro_server.types import Literal, NamedNode, Term, Triple

#: the KnowledgeCore release whose protocol this server speaks (``version()``)
PROTOCOL_VERSION: Final = "2.10.1"
SERVER_NAME: Final = "oro-shoes"


class Closing(enum.Enum):
    """``close``: no reply; the connection closes once its output is written."""

    CLOSE = "close"


CLOSE: Final = Closing.CLOSE
Result = Any | framing.NoValue | Closing | framing.Raw | framing.Json
Handler = Callable[[Session, Arguments], Awaitable[Result]]
#: how a method reads its argument lines
Decoder = Callable[[Signature, Sequence[str]], Values]


@dataclass(frozen=True, slots=True)
class Method:
    """One wire name: the signature ``methods()`` lists and the arguments bind to, the handler,
    how the lines are read, and, for a name both servers have, which form a call is in."""

    signature: Signature
    handler: Handler
    decode: Decoder = json_lines
    #: the positional and keyword values -> the oro-server form they are a call of, if any
    overload: Callable[[list[Any], dict[str, Any]], Method | None] | None = None

    def resolve(self, positional: list[Any], keywords: dict[str, Any]) -> Method:
        if self.overload is not None and (other := self.overload(positional, keywords)):
            return other
        return self


# -- introspection ------------------------------------------------------------------------------


async def hello(session: Session, args: Arguments) -> Result:
    return f"{SERVER_NAME}, speaking KnowledgeCore v.{PROTOCOL_VERSION}"


async def version(session: Session, args: Arguments) -> Result:
    return PROTOCOL_VERSION


async def close(session: Session, args: Arguments) -> Result:
    return CLOSE


# -- writes -------------------------------------------------------------------------------------


async def update(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    statements = args.texts_or_one("stmts")
    lifespan = args.seconds("lifespan")
    models = targets.resolve(kb, args.model_names("models"))
    kb.revise(update=statements, models=models, lifespan_s=lifespan or None)
    return framing.NO_VALUE


async def remove(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    statements = args.texts_or_one("stmts")
    models = targets.resolve(kb, args.model_names("models"))
    kb.revise(remove=statements, models=models)
    return framing.NO_VALUE


class Policy(enum.Enum):
    """``revise``'s policy methods: every add-like one is an update, ``retract`` a removal; the
    ``safe_*`` ones refuse (an error naming the rules and the clashing statements, nothing
    changed) an update that would make a model inconsistent."""

    ADD = "add"
    SAFE_ADD = "safe_add"
    UPDATE = "update"
    SAFE_UPDATE = "safe_update"
    REVISION = "revision"
    RETRACT = "retract"


async def revise(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    statements = args.texts("stmts")
    policy = args.raw("policy")
    if isinstance(policy, str):  # oro-server sends the policy as a JSON string
        try:
            policy = json.loads(policy)
        except json.JSONDecodeError:
            raise ArgumentError(
                f"{args.signature.text()}: 'policy' is a string but not a JSON object"
            ) from None
    if not isinstance(policy, dict):
        raise ArgumentError(f"{args.signature.text()}: 'policy' must be an object")
    choices = ", ".join(p.value for p in Policy)
    if "method" not in policy:
        raise ArgumentError(f"{args.signature.text()}: the policy has no 'method' ({choices})")
    try:
        method = Policy(policy["method"])
    except ValueError:
        raise ArgumentError(
            f"{args.signature.text()}: unknown policy method {policy['method']!r} ({choices})"
        ) from None
    unknown = set(policy) - {"method", "models", "lifespan"}
    if unknown:
        raise ArgumentError(
            f"{args.signature.text()}: the policy takes method, models and lifespan, not"
            f" {', '.join(sorted(unknown))}"
        )
    inner = Signature("policy", (Param("models", None), Param("lifespan", 0)))
    fields = inner.bind((), {k: v for k, v in policy.items() if k != "method"})
    models = targets.resolve(kb, fields.model_names("models"))
    if method is Policy.RETRACT:
        kb.revise(remove=statements, models=models)
    else:
        lifespan = fields.seconds("lifespan")
        safe = method in (Policy.SAFE_ADD, Policy.SAFE_UPDATE)
        kb.revise(
            update=statements,
            models=models,
            lifespan_s=lifespan or None,
            refuse_inconsistent=safe,
        )
    return framing.NO_VALUE


# -- queries ------------------------------------------------------------------------------------


def _variables(kb: KnowledgeBase, patterns: list[str]) -> list[str]:
    parsed = parse_patterns(patterns, max_chars=kb.settings.max_statement_chars)
    return pattern_variables(parsed)


def _selected(args: Arguments, variables: list[str]) -> list[str]:
    """``vars``: ``None``, ``[]`` or ``[""]`` for every variable; else names, ``?`` optional."""
    wanted = args.raw("vars")
    if wanted is None or wanted in ([], [""]):
        return variables
    if isinstance(wanted, str):
        wanted = [wanted]
    if not isinstance(wanted, list) or not all(isinstance(v, str) for v in wanted):
        raise ArgumentError(f"{args.signature.text()}: 'vars' must be a list of ?variables")
    return [v.removeprefix("?") for v in wanted]


async def find_rows(
    session: Session,
    patterns: list[str],
    shape: results.Projection,
    model: str,
    filters: Sequence[str] = (),
    *,
    inline: bool = True,
) -> list[results.Row]:
    """The rows of a find in one model: in memory within the inline budget (unless ``inline``
    is false: it was tried); past it, or with FILTER constraints, on the store's engine in a
    process under the query time limit."""
    services = session.services
    kb = services.kb
    if inline and not filters:
        budget_s = services.settings.inline_query_budget_s
        try:
            found = within_budget(
                lambda: kb.find(patterns, vars=shape.variables, model=model, budget_s=budget_s),
                budget_s,
            )
            return shape.rows(found)
        except QueryTimeout:
            pass  # too long for the event loop: the store's engine takes it, in a process
    prepared = kb.prepare_find(patterns, vars=shape.variables, filters=filters, model=model)
    if services.processes is None:
        return shape.rows(prepared())

    def run() -> bytes:
        return json.dumps(shape.rows(prepared())).encode()

    rows: list[results.Row] = json.loads(await session.offload(run, "find"))
    return rows


async def find(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    patterns = args.texts_or_one("patterns")
    variables = _variables(kb, patterns)
    models = targets.resolve(kb, args.model_names("models"))
    if not variables:  # KnowledgeCore's quirk: the patterns if they all hold, else []
        return patterns if await _every(session, patterns, models) else []
    shape = results.projection(_selected(args, variables))
    if len(models) == 1 and len(shape.columns) == 1:  # the common find: its JSON at once
        budget_s = session.services.settings.inline_query_budget_s
        try:
            found = within_budget(
                lambda: kb.find(patterns, vars=shape.variables, model=models[0], budget_s=budget_s),
                budget_s,
            )
        except QueryTimeout:
            return await find_rows(session, patterns, shape, models[0], inline=False)
        text = results.rows_json(shape, found)
        assert text is not None  # one column
        return framing.Json(text)
    rows: list[results.Row] = []
    for model in models:  # concatenated, as KnowledgeCore does
        rows.extend(await find_rows(session, patterns, shape, model))
    return rows


async def holds(session: Session, statements: list[str], model: str) -> bool:
    """Whether the statements (patterns allowed) hold: in memory within the inline budget,
    else on the store's engine, in a process (as over REST)."""
    services = session.services
    kb = services.kb
    try:
        return kb.check(statements, model=model, budget_s=services.settings.inline_query_budget_s)
    except QueryTimeout:
        pass
    prepared = kb.prepare_check(statements, model=model)
    if services.processes is None:
        return prepared()

    def run() -> bytes:
        return b"true" if prepared() else b"false"

    return await session.offload(run, "check") == b"true"


async def _every(session: Session, statements: list[str], models: list[str]) -> bool:
    return all([await holds(session, statements, m) for m in models])


async def _any(session: Session, statements: list[str], models: list[str]) -> bool:
    return any([await holds(session, statements, m) for m in models])


async def exist(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    statements = args.texts_or_one("raw_stmts")
    variables = _variables(kb, statements)
    models = targets.resolve(kb, args.model_names("models"))
    if variables:
        return await _any(session, statements, models)
    return await _every(session, statements, models)


async def sparql(session: Session, args: Arguments) -> Result:
    services = session.services
    kb = services.kb
    query = args.text("query")
    given = args.raw("model")
    names = args.model_names("model")
    models = targets.resolve(kb, names)
    if isinstance(given, list) and len(models) > 1:
        return framing.NO_VALUE  # KnowledgeCore answers a query over several models so
    form = query_form(query)
    if form is not None and form.is_graph:
        raise ArgumentError(f"{args.signature.text()}: SELECT and ASK queries only")
    prepared = kb.prepare_sparql(query, model=models[0])
    json_format = RESULT_FORMATS[0]

    def run() -> bytes:
        return serialize_result(prepared(), json_format)

    if services.processes is None:
        text = run()
    else:
        text = await session.offload(run, "sparql")
    document: dict[str, Any] = json.loads(text)
    document["query"] = query
    return document


# -- describing resources -----------------------------------------------------------------------

KINDS: Final[Mapping[LookupKind, str]] = {
    LookupKind.INSTANCE: "instance",
    LookupKind.CLASS: "class",
    LookupKind.OBJECT_PROPERTY: "object_property",
    LookupKind.DATATYPE_PROPERTY: "datatype_property",
    LookupKind.PROPERTY: "undecided",
    LookupKind.LITERAL: "literal",
}


async def lookup(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    term = args.text("term")
    found: list[list[str]] = []
    for model in targets.resolve(kb, args.model_names("models")):
        found.extend([results.name(t), KINDS[kind]] for t, kind in kb.lookup(term, model=model))
    return found


def _about(kb: KnowledgeBase, raw_term: str, model: str) -> list[Triple]:
    try:
        return kb.about(raw_term, model=model)
    except (ParseError, UnknownTerm):
        return []  # a text with spaces, or a term nothing mentions: its labels only


def _labelled(kb: KnowledgeBase, text: str, model: str) -> list[list[JSONValue]]:
    """``[s, "rdfs:label", label]`` for each label holding ``text``."""
    rows = kb.find(["?s rdfs:label ?label"], model=model)
    return [
        [results.name(row["s"]), "rdfs:label", row["label"].value]
        for row in rows
        if isinstance(row["label"], Literal) and text in row["label"].value
    ]


async def about(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    raw_term = args.text("raw_term")
    found: list[list[JSONValue]] = []
    for model in targets.resolve(kb, args.model_names("models")):
        found.extend(results.triples(_about(kb, raw_term, model)))
        found.extend(_labelled(kb, raw_term, model))
    return found


def labels_of(kb: KnowledgeBase, raw_term: str, model: str) -> dict[str, str]:
    """KnowledgeCore's labels: by language, and ``default`` (the untagged label, else the
    English one, else the term's short name)."""
    term = parse_term(raw_term, max_chars=kb.settings.max_statement_chars)
    labels: dict[str, str] = {}
    untagged: str | None = None
    for s, p, o in _about(kb, raw_term, model):
        if s == term and p == V.label and isinstance(o, Literal):
            if o.language:
                labels.setdefault(o.language, o.value)
            elif untagged is None or o.value < untagged:
                untagged = o.value
    labels["default"] = untagged or labels.get("en") or results.name(term)
    return labels


async def label(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    model = targets.resolve(kb, args.model_names("models"))[0]
    return labels_of(kb, args.text("term"), model)


def _classes(kb: KnowledgeBase, term: str, model: str, direct: bool) -> list[NamedNode]:
    try:
        return kb.classes_of(term, model=model, direct=direct)
    except UnknownTerm:
        return []


async def classesof(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    term = args.text("term")
    direct = args.flag("direct")
    found: list[str] = []
    for model in targets.resolve(kb, args.model_names("models")):
        found.extend(results.name(c) for c in _classes(kb, term, model, direct))
    return found


_SCHEMA: Final = frozenset({V.type, V.label, V.subClassOf, V.sameAs})


def _kind(kb: KnowledgeBase, term: Term, model: str) -> str:
    for found, kind in kb.lookup(results.name(term), model=model):
        if found == term:
            return KINDS[kind]
    return "undecided"


async def details(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    raw_term = args.text("raw_term")
    model = targets.one(kb, args.optional_text("model"))
    term = parse_term(raw_term, max_chars=kb.settings.max_statement_chars)
    kind = _kind(kb, term, model)

    def values(found: list[NamedNode], key: str) -> list[dict[str, str]]:
        return [
            {"id": results.name(c), key: labels_of(kb, results.name(c), model)["default"]}
            for c in found
        ]

    if kind == "class":
        attributes = [
            {
                "name": "Parents",
                "id": "superClasses",
                "values": values(kb.superclasses_of(raw_term, model=model, direct=True), "name"),
            },
            {
                "name": "Children",
                "id": "subClasses",
                "values": values(kb.subclasses_of(raw_term, model=model, direct=True), "label"),
            },
            {
                "name": "Instances",
                "id": "instances",
                "values": [
                    {
                        "id": results.name(i),
                        "label": labels_of(kb, results.name(i), model)["default"],
                    }
                    for i in kb.instances_of(raw_term, model=model, direct=True)
                    if isinstance(i, NamedNode)
                ],
            },
        ]
    else:
        classes = _classes(kb, raw_term, model, direct=True)
        attributes = [{"name": "Classes", "id": "classes", "values": values(classes, "label")}]
    relations = results.triples(
        t for t in _about(kb, raw_term, model) if t[0] == term and t[1] not in _SCHEMA
    )
    return {
        "id": results.name(term),
        "label": labels_of(kb, raw_term, model),
        "type": kind,
        "attributes": attributes,
        "relations": relations,
    }


async def subscribe(session: Session, args: Arguments) -> Result:
    return events.subscribe(
        session,
        args.texts_or_one("patterns"),
        args.flag("one_shot"),
        args.model_names("models"),
    )


async def clear(session: Session, args: Arguments) -> Result:
    """KnowledgeCore's reset: every model but the robot's goes, the robot's keeps only what a
    new model holds, and every ORO connection's subscriptions go (REST's stay)."""
    kb = session.services.kb
    gone: set[str] = set()
    for model in kb.models():
        if model != MYSELF and model not in gone:
            gone.update(kb.delete_model(model))  # an agent's takes its chains with it
    seed = set(seed_facts(MYSELF, kb.settings.robot_id))
    asserted = [t for t in kb.facts(model=MYSELF, inferred=False) if t not in seed]
    if asserted:
        kb.revise(remove=[terms.statement(t) for t in asserted], models=MYSELF)
    for other in list(session.services.sessions):
        other.unsubscribe_all()
    return framing.NO_VALUE
