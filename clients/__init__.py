"""Python clients of the knowledge server (``oro serve``), sync and async.

::

    from clients import KnowledgeClient

    with KnowledgeClient("http://127.0.0.1:6970") as kb:
        kb += ["W_BOX isOn TABLE"]     # an update, as pykb's +=
        kb["?x isOn TABLE"]            # [{"x": "W_BOX"}]
        kb["* isOn TABLE"]             # [{"var1": "W_BOX"}]
        sub = kb.subscribe(["?x isOn TABLE"], print)
        kb.subscribe(["?x isIn ROOM"])  # no callback: its events go to kb.events

The clients do not depend on the server package: they speak the HTTP API of
``docs/http-api.md`` and the events websocket of ``api/websockets.py``.
"""

from clients.errors import (
    ActionRefused,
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
    Consistency,
    Difference,
    Discrimination,
    Event,
    Find,
    Found,
    Health,
    HistoryEntry,
    Inconsistency,
    LookupResult,
    Revision,
    Similarity,
    Value,
)
from clients.worker import (
    DEFAULT_WORKER_URL,
    FrameChanges,
    ModelChanges,
    Replayed,
    WorkerClient,
    WorkerState,
)
from contracts.enums import ChangeKind, LookupKind, Memory, Trigger

__all__ = [
    "ALL",
    "DEFAULT_URL",
    "DEFAULT_WORKER_URL",
    "JSON",
    "MYSELF",
    "ActionRefused",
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
    "Find",
    "Found",
    "FrameChanges",
    "Health",
    "HistoryEntry",
    "Inconsistency",
    "Inconsistent",
    "KnowledgeClient",
    "LookupKind",
    "LookupResult",
    "Memory",
    "ModelChanges",
    "ModelExists",
    "NotFound",
    "OroClientError",
    "ParseError",
    "ProtocolError",
    "Replayed",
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
    "WorkerClient",
    "WorkerState",
]
