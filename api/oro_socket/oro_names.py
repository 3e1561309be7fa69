"""oro-server's names over the ORO socket (what pyoro and liboro call), each a typed handler.

Their arguments are read as oro-server writes them (:func:`~api.oro_socket.arguments.oro_lines`:
JSON, else ``[a, b]`` sets and bare strings). An agent is a model: ``myself``, ``default`` and
the robot's id are the robot's own. Memory profiles: ``SHORTTERM`` and ``EPISODIC`` give the
core's lifespans for them, ``LONGTERM`` and ``DEFAULT`` none. oro-server's overloads of names
KnowledgeCore also has (``find(var, patterns[, filters])``, ``lookup(id, type)``,
``clear(patterns)``, ``add(stmts, memProfile)``) are picked by their arguments
(:func:`find_form`, ...).

``registerEvent`` answers a bare id (not a JSON string), and its events carry the values of the
variable (``NEW_INSTANCE``, ``NEW_CLASS_INSTANCE``) or an empty line (``FACT_CHECKING``). Its
triggers: ``ON_TRUE`` fires when the facts come to hold (``FACT_CHECKING``) or with each new
instance (``NEW_*``, as oro-server); ``ON_FALSE`` when the patterns stop having any match (a
``NEW_*`` event then carries ``[]``: oro-server never fires these for ``NEW_*``); ``ON_TOGGLE``
both; the ``_ONE_SHOT`` forms once, then the event is gone. Matches that hold when it is
registered are not reported. Each counts against ``oro_max_subscriptions_per_connection``.
"""

from __future__ import annotations

import enum
import logging
import time
import uuid
from collections.abc import Mapping
from typing import Any, Final

from api import terms
from api.oro_socket import events, framing, results, targets
from api.oro_socket.arguments import ArgumentError, Arguments, Param, Signature
from api.oro_socket.methods import (
    KINDS,
    PROTOCOL_VERSION,
    SERVER_NAME,
    Result,
    find_rows,
    holds,
    labels_of,
)
from api.oro_socket.methods import details as kc_details
from api.oro_socket.session import Session, Watch
from contracts.enums import Memory, Trigger
from oro_server.events import Event
from oro_server.exceptions import InconsistentChange, UnknownTerm
from oro_server.grammar import parse_patterns, pattern_variables
from oro_server.namespaces import short_name
from oro_server.types import NamedNode, Term

_log = logging.getLogger(__name__)

#: oro-server's memory profiles: the core's, or ``None`` (kept until removed)
MEMORY_PROFILES: Final[Mapping[str, Memory | None]] = {
    "SHORTTERM": Memory.SHORTTERM,
    "EPISODIC": Memory.EPISODIC,
    "LONGTERM": None,
    "DEFAULT": None,
}
#: oro-server's lookup types, by the core's kinds
_ORO_KINDS: Final[Mapping[str, str]] = {
    "instance": "INSTANCE",
    "class": "CLASS",
    "object_property": "OBJECT_PROPERTY",
    "datatype_property": "DATATYPE_PROPERTY",
    "literal": "UNDEFINED",
    "undecided": "UNDEFINED",
}
ORO_TYPES: Final = frozenset(_ORO_KINDS.values())


def _agent(session: Session, args: Arguments, name: str = "agent") -> str:
    return targets.one(session.services.kb, args.text(name))


def _memory(args: Arguments, name: str) -> Memory | None:
    profile = args.raw(name)
    if profile is None:
        return None
    if not isinstance(profile, str) or profile.upper() not in MEMORY_PROFILES:
        raise ArgumentError(
            f"{args.signature.text()}: {name!r} is one of {', '.join(MEMORY_PROFILES)}"
        )
    return MEMORY_PROFILES[profile.upper()]


# -- writes -------------------------------------------------------------------------------------


async def _add(session: Session, args: Arguments, model: str) -> None:
    session.services.kb.revise(
        update=args.texts_or_one("stmts"), models=model, memory=_memory(args, "memProfile")
    )


async def add(session: Session, args: Arguments) -> Result:
    await _add(session, args, targets.one(session.services.kb, None))
    return framing.NO_VALUE


async def add_for_agent(session: Session, args: Arguments) -> Result:
    await _add(session, args, _agent(session, args))
    return framing.NO_VALUE


async def _safe_add(session: Session, args: Arguments, model: str) -> bool:
    """oro-server's ``safeAdd``: the statements are added unless they would make the model
    inconsistent; then nothing changes and the answer is ``false`` (as oro-server's), and the
    refusal, naming each rule and its clashing statements, is logged."""
    try:
        session.services.kb.revise(
            update=args.texts_or_one("stmts"),
            models=model,
            memory=_memory(args, "memProfile"),
            refuse_inconsistent=True,
        )
    except InconsistentChange as refused:
        _log.info("safeAdd refused: %s", refused.message)
        return False
    return True


async def safe_add(session: Session, args: Arguments) -> Result:
    return await _safe_add(session, args, targets.one(session.services.kb, None))


async def safe_add_for_agent(session: Session, args: Arguments) -> Result:
    return await _safe_add(session, args, _agent(session, args))


async def update_for_agent(session: Session, args: Arguments) -> Result:
    session.services.kb.revise(update=args.texts_or_one("stmts"), models=_agent(session, args))
    return framing.NO_VALUE


async def retract(session: Session, args: Arguments) -> Result:
    session.services.kb.revise(remove=args.texts_or_one("stmts"))
    return framing.NO_VALUE


async def remove_for_agent(session: Session, args: Arguments) -> Result:
    session.services.kb.revise(remove=args.texts_or_one("stmts"), models=_agent(session, args))
    return framing.NO_VALUE


async def clear_patterns(session: Session, args: Arguments) -> Result:
    session.services.kb.revise(remove=args.texts_or_one("patterns"))
    return framing.NO_VALUE


async def clear_for_agent(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    kb.revise(remove=args.texts_or_one("patterns"), models=_agent(session, args))
    return framing.NO_VALUE


# -- queries ------------------------------------------------------------------------------------


async def _oro_find(
    session: Session, variables: list[str], patterns: list[str], filters: list[str], model: str
) -> list[Any]:
    names = [v.removeprefix("?") for v in variables]
    shape = results.Projection(tuple((v, v) for v in names))
    rows = await find_rows(session, patterns, shape, model, filters)
    if len(names) == 1:
        return [row[names[0]] for row in rows if names[0] in row]
    return [[row.get(v) for v in names] for row in rows]


def _filters(args: Arguments) -> list[str]:
    return [] if args.raw("filters") is None else args.texts_or_one("filters")


async def find_var(session: Session, args: Arguments) -> Result:
    """``find(var, patterns[, filters])``: the values of one variable, a flat list."""
    model = targets.one(session.services.kb, None)
    patterns = args.texts_or_one("patterns")
    return await _oro_find(session, [args.text("var")], patterns, _filters(args), model)


async def find_vars(session: Session, args: Arguments) -> Result:
    """``find(vars, patterns, filters, agents)``: several variables, over several models."""
    kb = session.services.kb
    variables = args.texts_or_one("vars")
    patterns = args.texts_or_one("patterns")
    found: list[Any] = []
    for model in targets.resolve(kb, args.model_names("agents")):
        found.extend(await _oro_find(session, variables, patterns, _filters(args), model))
    return found


async def find_for_agent(session: Session, args: Arguments) -> Result:
    model = _agent(session, args)
    patterns = args.texts_or_one("patterns")
    return await _oro_find(session, [args.text("var")], patterns, _filters(args), model)


async def check(session: Session, args: Arguments) -> Result:
    statements = args.texts_or_one("stmts")
    return await holds(session, statements, targets.one(session.services.kb, None))


def _lookup(session: Session, text: str, model: str) -> list[tuple[str, str]]:
    kb = session.services.kb
    return [(results.name(t), _ORO_KINDS[KINDS[kind]]) for t, kind in kb.lookup(text, model=model)]


async def lookup_type(session: Session, args: Arguments) -> Result:
    """``lookup(id, type)``: the ids of that type."""
    wanted = args.text("type").upper()
    if wanted not in ORO_TYPES:
        raise ArgumentError(f"{args.signature.text()}: 'type' is one of {', '.join(ORO_TYPES)}")
    model = targets.one(session.services.kb, None)
    return [name for name, kind in _lookup(session, args.text("id"), model) if kind == wanted]


async def lookup_for_agent(session: Session, args: Arguments) -> Result:
    model = _agent(session, args)
    return [[name, kind] for name, kind in _lookup(session, args.text("id"), model)]


async def get_label(session: Session, args: Arguments) -> Result:
    model = targets.one(session.services.kb, None)
    return labels_of(session.services.kb, args.text("id"), model)["default"]


def _infos(session: Session, term: str, model: str) -> list[str]:
    try:
        return terms.statements(session.services.kb.about(term, model=model))
    except UnknownTerm:
        return []


async def get_infos(session: Session, args: Arguments) -> Result:
    return _infos(session, args.text("id"), targets.one(session.services.kb, None))


async def get_infos_for_agent(session: Session, args: Arguments) -> Result:
    return _infos(session, args.text("id"), _agent(session, args))


class Taxonomy(enum.Enum):
    CLASSES = "classes"
    INSTANCES = "instances"
    SUPERCLASSES = "superclasses"
    SUBCLASSES = "subclasses"


def _taxonomy(what: Taxonomy, direct: bool) -> Any:
    async def handler(session: Session, args: Arguments) -> Result:
        kb = session.services.kb
        model = targets.one(kb, None)
        term = args.text("id")
        found: list[Term]
        try:
            if what is Taxonomy.CLASSES:
                found = list(kb.classes_of(term, model=model, direct=direct))
            elif what is Taxonomy.INSTANCES:
                found = kb.instances_of(term, model=model, direct=direct)
            elif what is Taxonomy.SUPERCLASSES:
                found = list(kb.superclasses_of(term, model=model, direct=direct))
            else:
                found = list(kb.subclasses_of(term, model=model, direct=direct))
        except UnknownTerm:
            found = []
        named = [results.name(t) for t in found if isinstance(t, NamedNode)]
        return {name: labels_of(kb, name, model)["default"] for name in named}

    return handler


async def get_resource_details(session: Session, args: Arguments) -> Result:
    inner = Signature("details", (Param("raw_term"), Param("model", None)))
    return await kc_details(session, inner.bind([args.text("id")], {}))


async def get_similarities(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    model = targets.one(kb, None)
    shared = kb.similarities(args.text("a"), args.text("b"), model=model)
    return [f"? {short_name(p)} {short_name(v)}" for p, v in shared]


async def get_differences(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    model = targets.one(kb, None)
    a, b = args.text("a"), args.text("b")
    pairs: list[list[str]] = []
    for difference in kb.differences(a, b, model=model):
        sides = list(difference.values.items())
        if len(sides) != 2:
            continue
        (ta, va), (tb, vb) = sides
        for x in sorted(va, key=str):
            for y in sorted(vb, key=str):
                p = difference.property
                pairs.append([terms.statement((ta, p, x)), terms.statement((tb, p, y))])
    return pairs


async def _discriminate(session: Session, args: Arguments, model: str) -> Result:
    found = session.services.kb.discriminate(args.texts_or_one("concepts"), model=model)
    return [[results.name(p) for p in found.complete], [results.name(p) for p in found.partial]]


async def discriminate(session: Session, args: Arguments) -> Result:
    return await _discriminate(session, args, targets.one(session.services.kb, None))


async def discriminate_for_agent(session: Session, args: Arguments) -> Result:
    return await _discriminate(session, args, _agent(session, args))


async def check_consistency(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    return not kb.inconsistencies(model=targets.one(kb, None))


async def check_consistency_for_agent(session: Session, args: Arguments) -> Result:
    return not session.services.kb.inconsistencies(model=_agent(session, args))


async def list_agents(session: Session, args: Arguments) -> Result:
    return session.services.kb.models()


async def stats(session: Session, args: Arguments) -> Result:
    services = session.services
    return {
        "name": SERVER_NAME,
        "version": PROTOCOL_VERSION,
        "host": services.settings.oro_host,
        "uptime": round(time.time() - services.started_at, 3),
        "models": len(services.kb.models()),
        "connections": len(services.sessions),
    }


# -- events -------------------------------------------------------------------------------------


class EventType(enum.Enum):
    FACT_CHECKING = "FACT_CHECKING"
    NEW_INSTANCE = "NEW_INSTANCE"
    NEW_CLASS_INSTANCE = "NEW_CLASS_INSTANCE"


class EventTrigger(enum.Enum):
    ON_TRUE = "ON_TRUE"
    ON_TRUE_ONE_SHOT = "ON_TRUE_ONE_SHOT"
    ON_FALSE = "ON_FALSE"
    ON_FALSE_ONE_SHOT = "ON_FALSE_ONE_SHOT"
    ON_TOGGLE = "ON_TOGGLE"


def _choice(args: Arguments, name: str, choices: type[enum.Enum]) -> Any:
    text = args.text(name).upper()
    try:
        return choices(text)
    except ValueError:
        names = ", ".join(c.value for c in choices)
        raise ArgumentError(f"{args.signature.text()}: {name!r} is one of {names}") from None


def _core_triggers(kind: EventType, trigger: EventTrigger) -> tuple[Trigger, ...]:
    """The core's triggers behind an oro-server trigger: ``ON_TRUE`` is the facts coming to
    hold (``FACT_CHECKING``) or each new instance (``NEW_*``); ``ON_FALSE`` the patterns ceasing
    to have any match; ``ON_TOGGLE`` both."""
    on_true = Trigger.BECOMES_TRUE if kind is EventType.FACT_CHECKING else Trigger.NEW_MATCHES
    if trigger in (EventTrigger.ON_TRUE, EventTrigger.ON_TRUE_ONE_SHOT):
        return (on_true,)
    if trigger in (EventTrigger.ON_FALSE, EventTrigger.ON_FALSE_ONE_SHOT):
        return (Trigger.BECOMES_FALSE,)
    return (on_true, Trigger.BECOMES_FALSE)


async def _register(session: Session, args: Arguments, model: str) -> Result:
    kb = session.services.kb
    kind: EventType = _choice(args, "type", EventType)
    trigger: EventTrigger = _choice(args, "trigger", EventTrigger)
    if args.raw("patterns") is None:  # no variable named: the third argument is the patterns
        var, patterns = None, args.texts_or_one("var_or_patterns")
    else:
        var, patterns = (
            args.text("var_or_patterns").removeprefix("?"),
            args.texts_or_one("patterns"),
        )
    if kind is EventType.NEW_CLASS_INSTANCE:
        var = var or "instance"
        patterns = [f"?{var} rdf:type {patterns[0]}"] if len(patterns) == 1 else patterns
    parsed = parse_patterns(patterns, max_chars=kb.settings.max_statement_chars)
    variables = pattern_variables(parsed)
    if kind is not EventType.FACT_CHECKING:
        var = var or (variables[0] if variables else None)
        if var is None or var not in variables:
            raise ArgumentError(f"{args.signature.text()}: name a variable of the patterns")
    events.check_room(session, args.signature.name)
    wire = str(uuid.uuid4())
    triggers = _core_triggers(kind, trigger)
    one_shot = trigger in (EventTrigger.ON_TRUE_ONE_SHOT, EventTrigger.ON_FALSE_ONE_SHOT)

    def deliver(event: Event) -> None:
        if one_shot:
            session.forget(wire)
        if kind is EventType.FACT_CHECKING or var is None:
            payload: Any = framing.Raw("")
        else:
            payload = [results.value(b[var]) for b in event.bindings if var in b]
        session.send_from_any_thread(framing.event(wire, payload))

    core_ids = tuple(
        kb.subscribe(patterns, deliver, models=model, trigger=t, one_shot=one_shot)
        for t in triggers
    )
    session.subscriptions[wire] = Watch(core_ids, (model,))
    return framing.Raw(wire)


async def register_event(session: Session, args: Arguments) -> Result:
    return await _register(session, args, targets.one(session.services.kb, None))


async def register_event_for_agent(session: Session, args: Arguments) -> Result:
    return await _register(session, args, _agent(session, args))


async def clear_events(session: Session, args: Arguments) -> Result:
    session.unsubscribe_all()
    return framing.NO_VALUE


async def clear_events_for_agent(session: Session, args: Arguments) -> Result:
    session.unsubscribe_all(_agent(session, args))
    return framing.NO_VALUE


async def clear_event(session: Session, args: Arguments) -> Result:
    """``clearEvent(id)`` or ``clearEvent(agent, id)``."""
    wire = args.text("id") if args.raw("id") is not None else args.text("agent_or_id")
    if not session.unsubscribe(wire):
        raise ArgumentError(f"{args.signature.text()}: no event {wire!r} on this connection")
    return framing.NO_VALUE
