"""The knowledge server's own errors: those of its query processes and its SPARQL endpoint.

They hang on the branches of the project's one hierarchy (:mod:`contracts.errors`), and are
answered like every other error, at their class's status (:mod:`serving.errors`, the one map
from errors to HTTP)::

    OroError                        (contracts.errors)
    ├── QueryCrashed           500  query_crashed  a query process ended (a signal, an exit)
    │                                              before answering (``detail``: ``exit``)
    ├── Unavailable            503
    │   ├── Busy                    busy           no query process to be had (the client's
    │   │                                          share in use, or none could start)
    │   └── QueryOutOfMemory        query_memory   a query process past its memory limit
    └── RelayedError           (the child's)       an error a query process answered, raised
                                                   in the server with its status and kind

A query past its time limit is the core's :class:`~oro_server.exceptions.QueryTimeout` (503
``timeout``), wherever it was cut.
"""

from __future__ import annotations

from typing import Any

from contracts.errors import OroError, Unavailable


class QueryCrashed(OroError):
    """A query process ended before answering (``detail``: ``exit``, the signal or code)."""

    kind = "query_crashed"
    status = 500


class Busy(Unavailable):
    """No query process to be had: the client's share in use, or none could start."""

    kind = "busy"


class QueryOutOfMemory(Unavailable):
    """A query process needed more memory than a query may allocate (``detail``: ``limit``,
    the setting, and ``maximum``, bytes)."""

    kind = "query_memory"


class RelayedError(OroError):
    """An error a query process answered, raised in the server as it came: its ``status`` and
    ``kind`` are the process's, per instance."""

    kind = "relayed"

    def __init__(self, status: int, kind: str, message: str, **detail: Any) -> None:
        super().__init__(message, **detail)
        self.status = status
        self.kind = kind
