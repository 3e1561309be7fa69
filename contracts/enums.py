"""The enums both sides of the wire use, each defined once here.

They are ``StrEnum``s whose values are the wire's strings: ``Trigger.NEW_MATCHES ==
"new_matches"``, ``str(Memory.EPISODIC) == "episodic"``, they encode to JSON as their values, and
a plain string is accepted wherever one of them is (``Trigger("becomes_true")``). The core
(:mod:`oro_server`), the server (:mod:`api`) and the client (:mod:`clients`) import them from here.
"""

from __future__ import annotations

import enum


class Trigger(enum.StrEnum):
    """When a subscription fires (ORO's event triggers)."""

    #: with the bindings that did not match before the change
    NEW_MATCHES = "new_matches"
    #: when the whole pattern set starts to hold
    BECOMES_TRUE = "becomes_true"
    #: when the whole pattern set stops holding (no bindings)
    BECOMES_FALSE = "becomes_false"


class Memory(enum.StrEnum):
    """ORO's memory profiles: how long an added statement lives unless told otherwise."""

    LONGTERM = "longterm"
    EPISODIC = "episodic"
    SHORTTERM = "shortterm"


class ChangeKind(enum.StrEnum):
    """What happened to a statement in a model's history."""

    ADDED = "added"
    REMOVED = "removed"


class LookupKind(enum.StrEnum):
    """What a looked-up id names."""

    INSTANCE = "instance"
    CLASS = "class"
    OBJECT_PROPERTY = "object_property"
    DATATYPE_PROPERTY = "datatype_property"
    PROPERTY = "property"
    LITERAL = "literal"
