"""A query answered on the event loop within its budget of the loop's own work.

The core's in-memory evaluation gives up (:class:`~oro_server.exceptions.QueryTimeout`) once its
wall-clock budget (``inline_query_budget_s``) has gone, and the caller then hands the query to a
query process: what keeps a heavy query from holding the loop. On a loaded machine a small
query's budget can go while the server waits for a CPU, not while it evaluates: handing that
query to a process (a fork of the server) then costs far more than evaluating it. So
:func:`within_budget` tries once more, inline, when the attempt that gave up used less than half
its budget of the loop thread's CPU time; a query that used its budget's worth goes to its
process at once.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

from oro_server.exceptions import QueryTimeout

T = TypeVar("T")


def within_budget(
    evaluate: Callable[[], T],
    budget_s: float,
    cpu_time: Callable[[], float] = time.thread_time,
) -> T:
    """``evaluate()`` (which raises :class:`QueryTimeout` past ``budget_s``), called again once
    when it gave up having used less than half of ``budget_s`` of this thread's CPU time; its
    :class:`QueryTimeout` otherwise, or the second attempt's."""
    began = cpu_time()
    try:
        return evaluate()
    except QueryTimeout:
        if cpu_time() - began >= budget_s / 2:
            raise
    return evaluate()
