"""``subscribe``: KnowledgeCore's events, on the subscribing connection.

A subscription watches patterns in models (``None``: the robot's; ``["all"]``: the models that
exist now). After each write, over this socket or over REST, the rows that are new since the
last write go to the connection as ``event\\n<id>\\n<rows>\\n#end#\\n``, shaped like ``find``'s
(:mod:`api.oro_socket.results`); matches that already held at subscription time are not
reported, and a match that goes and comes back fires again. A one-shot subscription fires once,
on its first match, and is then gone.

The id is KnowledgeCore's: ``evt_`` and the MD5 of the sorted patterns, the one-shot flag and
the sorted models, so identical subscriptions share an id. A connection that subscribes twice to
the same thing holds one subscription (each event comes once). Patterns without a variable are
an error, as in KnowledgeCore. A connection holds at most
``oro_max_subscriptions_per_connection``; its subscriptions go when it closes.
"""

from __future__ import annotations

import hashlib

from api.oro_socket import framing, results, targets
from api.oro_socket.arguments import ArgumentError
from api.oro_socket.session import Session, Watch
from contracts.enums import Trigger
from oro_server.events import Event
from oro_server.grammar import parse_patterns, pattern_variables


def wire_id(patterns: list[str], one_shot: bool, models: list[str] | None) -> str:
    """KnowledgeCore's id: ``models`` as given (``None``: ``['default']``)."""
    names = sorted(models) if models else [targets.DEFAULT]
    text = str(sorted(patterns)) + str(one_shot) + str(names)
    return "evt_" + hashlib.md5(text.encode("utf-8"), usedforsecurity=False).hexdigest()


def check_room(session: Session, method: str) -> None:
    """Refuse one more subscription on a connection that holds the most it may."""
    limit = session.services.settings.oro_max_subscriptions_per_connection
    if len(session.subscriptions) >= limit:
        raise ArgumentError(
            f"{method}: this connection already holds {limit} subscriptions, the most one may"
            " hold (oro_max_subscriptions_per_connection)"
        )


def subscribe(
    session: Session, patterns: list[str], one_shot: bool, models: list[str] | None
) -> str:
    kb = session.services.kb
    parsed = parse_patterns(patterns, max_chars=kb.settings.max_statement_chars)
    variables = pattern_variables(parsed)
    if not variables:
        raise ArgumentError(
            f"subscribe: the patterns {patterns!r} have no variable: nothing to report"
        )
    subscription = wire_id(patterns, one_shot, models)
    if subscription in session.subscriptions:
        return subscription
    check_room(session, "subscribe")
    shape = results.projection(variables)

    def deliver(event: Event) -> None:
        if one_shot:
            session.forget(subscription)
        rows = shape.rows(event.bindings)
        if rows:
            session.send_from_any_thread(framing.event(subscription, rows))

    chosen = targets.resolve(kb, models)
    core_id = kb.subscribe(
        patterns, deliver, models=chosen, trigger=Trigger.NEW_MATCHES, one_shot=one_shot
    )
    session.subscriptions[subscription] = Watch((core_id,), tuple(chosen))
    return subscription
