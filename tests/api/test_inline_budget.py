"""A query whose budget went to waiting for a CPU is tried once more inline; one that used its
budget's worth of the loop's CPU time goes to its process at once."""

from __future__ import annotations

import pytest

from api.inline_budget import within_budget
from oro_server.exceptions import QueryTimeout


class _Attempts:
    """Each call: the CPU time it uses (seconds), then its outcome (a value, or a timeout)."""

    def __init__(self, *attempts: tuple[float, str | None]) -> None:
        self.attempts = list(attempts)
        self.clock = 0.0
        self.calls = 0

    def cpu_time(self) -> float:
        return self.clock

    def evaluate(self) -> str:
        used, outcome = self.attempts[self.calls]
        self.calls += 1
        self.clock += used
        if outcome is None:
            raise QueryTimeout("the in-memory evaluation took more than 0.004 s", budget_s=0.004)
        return outcome


def test_an_answer_in_budget_is_the_first_attempts() -> None:
    attempts = _Attempts((0.001, "rows"))
    assert within_budget(attempts.evaluate, 0.004, attempts.cpu_time) == "rows"
    assert attempts.calls == 1


def test_a_budget_lost_to_waiting_is_tried_once_more() -> None:
    attempts = _Attempts((0.0005, None), (0.0005, "rows"))  # timed out on 0.5 ms of CPU
    assert within_budget(attempts.evaluate, 0.004, attempts.cpu_time) == "rows"
    assert attempts.calls == 2


def test_a_query_that_used_its_budget_goes_to_its_process() -> None:
    attempts = _Attempts((0.002, None), (0.0, "never asked"))  # half the budget: heavy
    with pytest.raises(QueryTimeout):
        within_budget(attempts.evaluate, 0.004, attempts.cpu_time)
    assert attempts.calls == 1


def test_the_second_attempt_is_the_last() -> None:
    attempts = _Attempts((0.0, None), (0.0, None), (0.0, "never asked"))
    with pytest.raises(QueryTimeout):
        within_budget(attempts.evaluate, 0.004, attempts.cpu_time)
    assert attempts.calls == 2
