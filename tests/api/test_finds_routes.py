"""``POST /finds``: several finds over several models, answered at one revision."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from oro_server import matching
from oro_server.exceptions import QueryTimeout
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings
from tests.api.rest import SCENE, add, error, ok, revision


@pytest.fixture
def scene(client: TestClient) -> TestClient:
    add(client, [*SCENE, "W_BOX isOn TABLE", "B_BOX isOn TABLE"])
    add(client, ["W_BOX isOn TABLE"], model="PATRICK")
    return client


def finds(client: TestClient, *batch: dict[str, Any]) -> Any:
    return client.post("/finds", json={"finds": list(batch)})


def test_each_find_is_answered_in_its_model_in_order(scene: TestClient) -> None:
    answer = ok(
        finds(
            scene,
            {"model": "myself", "patterns": ["?x isAt TABLE"], "vars": ["x"]},
            {"model": "PATRICK", "patterns": ["?x isAt TABLE"]},
            {"model": "BOB", "patterns": ["?x isAt TABLE"]},
            {"model": "myself", "patterns": ["?x isAt TABLE"], "filters": ["?x != :W_BOX"]},
        )
    )

    assert answer["revision"] == revision(scene)
    assert [sorted(r["results"], key=str) for r in answer["results"]] == [
        [{"x": "B_BOX"}, {"x": "W_BOX"}],
        [{"x": "W_BOX"}],
        [],
        [{"x": "B_BOX"}],
    ]


def test_each_answer_is_what_its_own_find_answers(scene: TestClient) -> None:
    one = {"patterns": ["?x isAt ?y", "?x hasColor ?c"], "vars": ["x", "c"]}
    alone = ok(scene.post("/models/myself/find", json=one))

    answer = ok(finds(scene, {"model": "myself", **one}))

    assert answer["results"] == [alone]


def test_a_batch_past_the_inline_budget_is_answered_by_a_query_process() -> None:
    """A find longer than the inline budget sends the whole batch to a process forked at one
    revision: the same answers, the same revision (here every find is "too long")."""
    with KnowledgeBase(CoreSettings()) as kb:
        app = create_app(ServerSettings(memory=True, inline_query_budget_s=1e-9), kb=kb)
        with TestClient(app) as client:
            add(client, [*SCENE, "W_BOX isOn TABLE"])
            add(client, ["B_BOX isOn TABLE"], model="PATRICK")

            answer = ok(
                finds(
                    client,
                    {"model": "myself", "patterns": ["?x isAt TABLE"]},
                    {"model": "PATRICK", "patterns": ["?x isAt TABLE"]},
                )
            )

            assert answer == {
                "revision": revision(client),
                "results": [{"results": [{"x": "W_BOX"}]}, {"results": [{"x": "B_BOX"}]}],
            }
            missing = finds(
                client,
                {"model": "myself", "patterns": ["?x isAt TABLE"]},
                {"model": "NOBODY", "patterns": ["?x isAt TABLE"]},
            )
            assert error(missing, 404, "unknown_model")["detail"]["field"] == "body.finds.1.model"


def test_a_batch_whose_budget_went_to_waiting_is_tried_once_more_inline(
    scene: TestClient, server_kb: KnowledgeBase, monkeypatch: pytest.MonkeyPatch
) -> None:
    """As a find's route does (:mod:`api.inline_budget`): a batch that gave up having used
    next to none of the loop's CPU time is answered in memory, not forked for."""
    find_each: Callable[..., Any] = server_kb.find_each
    calls: list[int] = []

    def gives_up_at_once_the_first_time(*args: Any, **kwargs: Any) -> Any:
        calls.append(len(calls))
        if len(calls) == 1:
            raise QueryTimeout("the batch's in-memory evaluation took more than 0 s", budget_s=0)
        return find_each(*args, **kwargs)

    def no_process(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the batch went to a query process")

    monkeypatch.setattr(server_kb, "find_each", gives_up_at_once_the_first_time)
    monkeypatch.setattr(server_kb, "prepare_find_each", no_process)

    answer = ok(finds(scene, {"model": "PATRICK", "patterns": ["?x isAt TABLE"]}))

    assert answer["results"] == [{"results": [{"x": "W_BOX"}]}]
    assert len(calls) == 2


# -- bad finds: nothing answered, the find named ------------------------------------------------


def test_an_unknown_model_is_404_naming_the_find(scene: TestClient) -> None:
    good = {"model": "myself", "patterns": ["?x isAt TABLE"]}
    response = finds(scene, good, good, good, {"model": "NOBODY", "patterns": ["?x isAt TABLE"]})

    body = error(response, 404, "unknown_model")
    assert body["detail"]["field"] == "body.finds.3.model"
    assert body["detail"]["find"] == 3
    assert body["detail"]["model"] == "NOBODY"
    assert body["message"].startswith("body.finds.3.model: ")
    assert "NOBODY" in body["message"]


@pytest.mark.parametrize(
    ("model", "reason"),
    [("PATRICK~PATRICK", "twice"), ("PATRICK BOB", "' '"), ("all", "every model")],
)
def test_a_model_that_cannot_be_is_400_naming_the_find(
    scene: TestClient, model: str, reason: str
) -> None:
    response = finds(
        scene,
        {"model": "myself", "patterns": ["?x isAt TABLE"]},
        {"model": model, "patterns": ["?x isAt TABLE"]},
    )

    body = error(response, 400, "invalid_model_name")
    assert body["detail"]["field"] == "body.finds.1.model"
    assert reason in body["message"]


def test_a_pattern_that_does_not_parse_is_400_naming_the_find(scene: TestClient) -> None:
    response = finds(
        scene,
        {"model": "myself", "patterns": ["?x isAt TABLE"]},
        {"model": "NOBODY", "patterns": ["?x isAt TABLE"]},
        {"model": "myself", "patterns": ["?x isAt"]},
    )

    # every find is parsed before any model is looked at
    body = error(response, 400, "parse_error")
    assert body["detail"]["field"] == "body.finds.2.patterns"
    assert body["detail"]["statement"] == "?x isAt"


def test_an_unknown_variable_is_400_naming_the_find(scene: TestClient) -> None:
    response = finds(scene, {"model": "myself", "patterns": ["?x isAt TABLE"], "vars": ["y"]})

    body = error(response, 400, "invalid_argument")
    assert body["detail"]["field"] == "body.finds.0.vars"
    assert body["detail"]["variable"] == "y"


def test_a_bad_filter_is_400_naming_the_find(scene: TestClient) -> None:
    response = finds(
        scene,
        {"model": "myself", "patterns": ["?x isAt TABLE"]},
        {"model": "myself", "patterns": ["?x isAt TABLE"], "filters": [""]},
    )

    body = error(response, 400, "filter_error")
    assert body["detail"]["field"] == "body.finds.1.filters"


@pytest.mark.parametrize(
    ("batch", "field"),
    [
        ([{"model": "myself"}], "body.finds.0.patterns"),
        ([{"patterns": ["?x isAt TABLE"]}], "body.finds.0.model"),
        ([{"model": "myself", "patterns": "?x isAt TABLE"}], "body.finds.0.patterns"),
        ([{"model": "myself", "patterns": [], "limit": 3}], "body.finds.0.limit"),
        ([], "body.finds"),
        ([{"model": "myself", "patterns": ["?x a ?y"]}] * 257, "body.finds"),
    ],
)
def test_a_find_that_does_not_fit_the_schema_is_422_naming_it(
    scene: TestClient, batch: list[dict[str, Any]], field: str
) -> None:
    response = scene.post("/finds", json={"finds": batch})

    body = error(response, 422, "schema")
    assert [p["field"] for p in body["detail"]] == [field]


def test_an_empty_pattern_list_is_400_naming_the_find(scene: TestClient) -> None:
    response = finds(scene, {"model": "myself", "patterns": []})

    assert error(response, 400, "invalid_argument")["detail"]["field"] == "body.finds.0.patterns"


# -- one revision ---------------------------------------------------------------------------------


class FairLock:
    """The knowledge base's lock, made fair: a thread that waits for it says so (``contended``)
    and gets it as soon as it is released, before any other thread takes it again. So a write
    waiting while finds are answered lands between two of them wherever the lock is released
    between them, and only where it is held throughout does it come after them all."""

    def __init__(self, contended: threading.Event) -> None:
        self._lock = threading.RLock()
        self._turns = threading.Condition()
        self._waiting = 0
        self._owner: int | None = None
        self._depth = 0
        self._contended = contended

    def __enter__(self) -> None:
        me = threading.get_ident()
        if self._owner != me:
            with self._turns:
                self._turns.wait_for(lambda: self._waiting == 0)  # a waiting thread goes first
        if not self._lock.acquire(blocking=False):
            with self._turns:
                self._waiting += 1
            self._contended.set()
            self._lock.acquire()
            with self._turns:
                self._waiting -= 1
                self._turns.notify_all()
        self._owner = me
        self._depth += 1

    def __exit__(self, *exc: object) -> None:
        self._depth -= 1
        if self._depth == 0:
            self._owner = None
        self._lock.release()


#: the finds answered in memory however long the frame takes to be let in (past the inline
#: budget the batch would go to a query process, forked once the frame has committed)
PATIENT = ServerSettings(memory=True, inline_query_budget_s=600.0)


@pytest.mark.parametrize("server_settings", [PATIENT], ids=["patient"])
def test_a_write_during_the_finds_commits_after_them_not_between(
    scene: TestClient,
    server_kb: KnowledgeBase,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A frame moves the white box in the robot's model and Patrick's while the first find is
    being answered: asked one by one, the second find would see it (the robot's model before
    the frame, Patrick's after); here every find sees the revision before it, and the frame
    commits once they are answered."""
    before = revision(scene)
    #: the frame is either committed (as it could be between finds asked one by one) or waiting
    stopped = threading.Event()
    monkeypatch.setattr(server_kb, "_lock", FairLock(stopped))

    def frame() -> None:
        server_kb.revise(
            add=["W_BOX isOn SHELF"], remove=["W_BOX isOn TABLE"], models=["myself", "PATRICK"]
        )
        stopped.set()

    writer = threading.Thread(target=frame)
    solutions: Callable[..., Any] = matching.solutions

    def first_find_lets_the_frame_in(*args: Any, **kwargs: Any) -> Any:
        if writer.ident is None:
            writer.start()
            assert stopped.wait(timeout=60)  # a bound only against a hang
        return solutions(*args, **kwargs)

    monkeypatch.setattr(matching, "solutions", first_find_lets_the_frame_in)
    where = {"patterns": ["W_BOX isOn ?place"]}
    answer = ok(finds(scene, {"model": "myself", **where}, {"model": "PATRICK", **where}))
    writer.join()

    assert answer["revision"] == before
    assert answer["results"] == [{"results": [{"place": "TABLE"}]}] * 2
    assert revision(scene) == before + 1
    after = ok(finds(scene, {"model": "myself", **where}, {"model": "PATRICK", **where}))
    assert after == {"revision": before + 1, "results": [{"results": [{"place": "SHELF"}]}] * 2}
