from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from contracts.enums import Memory
from oro_server.exceptions import InvalidArgument
from oro_server.lifespans import ExpiryQueue, lifespan_for
from oro_server.namespaces import oro
from oro_server.settings import CoreSettings
from oro_server.types import Triple


def t(n: int) -> Triple:
    return (oro(f"s{n}"), oro("p"), oro(f"o{n}"))


def test_due_in_deadline_order_and_grouped_by_model() -> None:
    queue = ExpiryQueue()
    queue.schedule("myself", [t(1), t(2)], 10.0)
    queue.schedule("bob", [t(3)], 5.0)
    queue.schedule("myself", [t(4)], 20.0)
    assert len(queue) == 4
    assert queue.next_deadline() == 5.0

    assert queue.due(4.9) == {}
    assert queue.due(5.0) == {"bob": {t(3)}}
    assert queue.next_deadline() == 10.0
    assert queue.due(15.0) == {"myself": {t(1), t(2)}}
    assert len(queue) == 1
    assert queue.due(100.0) == {"myself": {t(4)}}
    assert len(queue) == 0
    assert queue.next_deadline() is None
    assert queue.due(1000.0) == {}


def test_due_groups_several_models_at_once() -> None:
    queue = ExpiryQueue()
    queue.schedule("myself", [t(1)], 1.0)
    queue.schedule("bob", [t(1), t(2)], 2.0)
    assert queue.due(3.0) == {"myself": {t(1)}, "bob": {t(1), t(2)}}


def test_reschedule_replaces_the_deadline() -> None:
    queue = ExpiryQueue()
    queue.schedule("myself", [t(1)], 10.0)
    queue.schedule("myself", [t(1)], 30.0)  # later
    assert len(queue) == 1
    assert queue.deadline_of("myself", t(1)) == 30.0
    assert queue.due(20.0) == {}
    assert queue.next_deadline() == 30.0

    queue.schedule("myself", [t(1)], 5.0)  # earlier
    assert queue.next_deadline() == 5.0
    assert queue.due(5.0) == {"myself": {t(1)}}
    assert queue.due(100.0) == {}
    assert queue.deadline_of("myself", t(1)) is None


def test_cancel_and_drop_model() -> None:
    queue = ExpiryQueue()
    queue.schedule("myself", [t(1), t(2)], 10.0)
    queue.schedule("bob", [t(1)], 10.0)
    queue.cancel("myself", [t(1), t(9)])
    queue.cancel("nobody", [t(1)])
    assert len(queue) == 2
    assert queue.deadline_of("myself", t(1)) is None
    assert queue.deadline_of("bob", t(1)) == 10.0

    queue.drop_model("bob")
    assert len(queue) == 1
    assert queue.due(10.0) == {"myself": {t(2)}}


def test_cancel_then_schedule_again_fires_once() -> None:
    queue = ExpiryQueue()
    queue.schedule("myself", [t(1)], 10.0)
    queue.cancel("myself", [t(1)])
    assert queue.next_deadline() is None
    queue.schedule("myself", [t(1)], 10.0)
    assert queue.due(10.0) == {"myself": {t(1)}}
    assert queue.due(10.0) == {}


def test_schedule_rejects_non_finite_deadline() -> None:
    with pytest.raises(InvalidArgument):
        ExpiryQueue().schedule("myself", [t(1)], math.nan)


def test_many_reschedules_keep_the_heap_small() -> None:
    queue = ExpiryQueue()
    for i in range(10_000):
        queue.schedule("myself", [t(i % 10)], float(i))
    assert len(queue) == 10
    assert len(queue._heap) < 200
    assert queue.next_deadline() == 9990.0
    assert queue.due(math.inf) == {"myself": {t(i) for i in range(10)}}


@given(
    st.lists(
        st.tuples(
            st.sampled_from(["schedule", "cancel", "drop", "due"]),
            st.sampled_from(["a", "b"]),
            st.integers(0, 5),
            st.integers(0, 50),
        ),
        max_size=60,
    )
)
def test_queue_matches_a_plain_dict(ops: list[tuple[str, str, int, int]]) -> None:
    queue = ExpiryQueue()
    model_deadlines: dict[tuple[str, Triple], float] = {}
    for op, model, n, when in ops:
        if op == "schedule":
            queue.schedule(model, [t(n)], float(when))
            model_deadlines[(model, t(n))] = float(when)
        elif op == "cancel":
            queue.cancel(model, [t(n)])
            model_deadlines.pop((model, t(n)), None)
        elif op == "drop":
            queue.drop_model(model)
            model_deadlines = {k: v for k, v in model_deadlines.items() if k[0] != model}
        else:
            expected: dict[str, set[Triple]] = {}
            for (m, triple), deadline in list(model_deadlines.items()):
                if deadline <= when:
                    expected.setdefault(m, set()).add(triple)
                    del model_deadlines[(m, triple)]
            assert queue.due(float(when)) == expected
        assert len(queue) == len(model_deadlines)
        assert queue.next_deadline() == min(model_deadlines.values(), default=None)
        for (m, triple), deadline in model_deadlines.items():
            assert queue.deadline_of(m, triple) == deadline


def test_lifespan_for_memory_profiles() -> None:
    settings = CoreSettings()
    assert lifespan_for(Memory.SHORTTERM, None, settings) == 10.0
    assert lifespan_for(Memory.EPISODIC, None, settings) == 300.0
    assert lifespan_for(Memory.LONGTERM, None, settings) is None
    assert lifespan_for(None, None, settings) is None
    custom = CoreSettings(memory_lifespans_s={Memory.SHORTTERM: 2.5})
    assert lifespan_for(Memory.SHORTTERM, None, custom) == 2.5


def test_explicit_lifespan_wins() -> None:
    settings = CoreSettings()
    assert lifespan_for(Memory.SHORTTERM, 42.0, settings) == 42.0
    assert lifespan_for(Memory.LONGTERM, 1, settings) == 1.0
    assert lifespan_for(None, 0.0, settings) == 0.0


@pytest.mark.parametrize("bad", [-1.0, -0.001, math.nan, math.inf, -math.inf])
def test_lifespan_validation(bad: float) -> None:
    with pytest.raises(InvalidArgument) as error:
        lifespan_for(None, bad, CoreSettings())
    assert error.value.detail["field"] == "lifespan"
    assert "lifespan" in str(error.value)
