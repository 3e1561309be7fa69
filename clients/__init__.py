"""Python clients of the knowledge server (``oro serve``), sync and async.

::

    from clients import KnowledgeClient

    with KnowledgeClient("http://127.0.0.1:6970") as kb:
        kb += ["W_BOX isOn TABLE"]
        kb["?x isOn TABLE"]            # [{"x": "W_BOX"}]
        sub = kb.subscribe(["?x isOn TABLE"], print)

The clients do not depend on the server package: they speak the HTTP API of
``docs/http-api.md`` and the events websocket of ``api/websockets.py``.
"""

from clients.errors import (
    BadRequest,
    Conflict,
    Inconsistent,
    ModelExists,
    NotFound,
    OroClientError,
    ParseError,
    ProtocolError,
    ServerError,
    Timeout,
    TooLarge,
    TransportError,
    Unauthorized,
    UnknownModel,
    UnknownTerm,
)
from clients.knowledge import ALL, DEFAULT_URL, MYSELF, AsyncKnowledgeClient, KnowledgeClient
from clients.subscriptions import AsyncSubscription, Subscription
from clients.types import (
    JSON,
    Binding,
    Change,
    ChangeKind,
    Consistency,
    Difference,
    Discrimination,
    Event,
    Health,
    HistoryEntry,
    Inconsistency,
    LookupKind,
    LookupResult,
    Memory,
    Revision,
    Similarity,
    Trigger,
    Value,
)

__all__ = [
    "ALL",
    "DEFAULT_URL",
    "JSON",
    "MYSELF",
    "AsyncKnowledgeClient",
    "AsyncSubscription",
    "BadRequest",
    "Binding",
    "Change",
    "ChangeKind",
    "Conflict",
    "Consistency",
    "Difference",
    "Discrimination",
    "Event",
    "Health",
    "HistoryEntry",
    "Inconsistency",
    "Inconsistent",
    "KnowledgeClient",
    "LookupKind",
    "LookupResult",
    "Memory",
    "ModelExists",
    "NotFound",
    "OroClientError",
    "ParseError",
    "ProtocolError",
    "Revision",
    "ServerError",
    "Similarity",
    "Subscription",
    "Timeout",
    "TooLarge",
    "TransportError",
    "Trigger",
    "Unauthorized",
    "UnknownModel",
    "UnknownTerm",
    "Value",
]
