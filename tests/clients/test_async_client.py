"""The async client over the real app in-process (``httpx.ASGITransport``, the app's lifespan
run on the test's loop): the same methods as the sync twin, awaited, and the same errors."""

from __future__ import annotations

import time
from collections.abc import AsyncIterator

import httpx
import pytest
from fastapi import FastAPI

from clients import (
    AsyncKnowledgeClient,
    ChangeKind,
    Consistency,
    Difference,
    Find,
    Found,
    Health,
    Inconsistent,
    KnowledgeClient,
    LookupKind,
    LookupResult,
    ParseError,
    Revision,
    Similarity,
    TransportError,
    UnknownModel,
    UnknownTerm,
)
from oro_server.kb import KnowledgeBase
from tests.clients.conftest import SCENE

pytestmark = pytest.mark.anyio


@pytest.fixture
def anyio_backend() -> str:
    return "asyncio"


@pytest.fixture
async def http(app: FastAPI) -> AsyncIterator[httpx.AsyncClient]:
    """The app in-process; ASGITransport does not run the lifespan, so it is run here."""
    async with app.router.lifespan_context(app):
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://test") as client:
            yield client


@pytest.fixture
async def kb(http: httpx.AsyncClient) -> AsyncIterator[AsyncKnowledgeClient]:
    async with AsyncKnowledgeClient(http=http) as knowledge:
        yield knowledge


@pytest.fixture
async def scene(kb: AsyncKnowledgeClient, server_kb: KnowledgeBase) -> AsyncKnowledgeClient:
    server_kb.add(SCENE)
    return kb


def test_the_async_client_has_the_sync_clients_methods_but_no_sugar() -> None:
    def public(cls: type) -> set[str]:
        return {n for n in vars(cls) if not n.startswith("_")}

    assert public(AsyncKnowledgeClient) == public(KnowledgeClient)
    for sugar in ("__iadd__", "__isub__", "__getitem__", "__contains__"):
        assert hasattr(KnowledgeClient, sugar)
        assert not hasattr(AsyncKnowledgeClient, sugar)


async def test_add_find_check_remove(kb: AsyncKnowledgeClient, server_kb: KnowledgeBase) -> None:
    revision = await kb.add(["W_BOX isOn TABLE"])

    assert isinstance(revision, Revision)
    assert revision.changes["myself"].added == ("W_BOX isOn TABLE",)
    assert "W_BOX isAt TABLE" in revision.changes["myself"].inferred_added
    assert server_kb.check(["W_BOX isAt TABLE"])
    assert await kb.find("?x isAt TABLE") == [{"x": "W_BOX"}]
    assert await kb.find(["?x isOn ?y"], vars=["y"]) == [{"y": "TABLE"}]
    assert await kb.check(["W_BOX isAt TABLE"]) is True

    await kb.remove(["W_BOX isOn *"])

    assert await kb.check("W_BOX isAt TABLE") is False


async def test_find_each_answers_every_model_at_one_revision(
    scene: AsyncKnowledgeClient, server_kb: KnowledgeBase
) -> None:
    server_kb.add(["W_BOX isOn SHELF"], models="PATRICK")

    found = await scene.find_each(
        [Find("?x isOn TABLE", filters=["?x != :W_BOX"]), Find("W_BOX isOn ?y", model="PATRICK")]
    )

    assert found == Found(server_kb.revision, ([{"x": "B_BOX"}], [{"y": "SHELF"}]))
    with pytest.raises(UnknownModel, match=r"body\.finds\.0\.model"):
        await scene.find_each([Find("?x isOn TABLE", model="NOBODY")])


async def test_revise_and_update(kb: AsyncKnowledgeClient, server_kb: KnowledgeBase) -> None:
    await kb.add(["B_BOX hasKnownLocation false"])
    revision = await kb.update(["B_BOX hasKnownLocation true"])
    assert revision.changes["myself"].removed == ("B_BOX hasKnownLocation false",)

    with pytest.raises(Inconsistent):
        await kb.revise(add=["X rdf:type Human", "X rdf:type Table"], refuse_inconsistent=True)
    assert not server_kb.check(["X rdf:type Human"])


async def test_descriptions(scene: AsyncKnowledgeClient) -> None:
    assert "W_BOX isOn TABLE" in await scene.about("W_BOX")
    assert await scene.lookup("white box") == [
        LookupResult("W_BOX", LookupKind.INSTANCE, "white box")
    ]
    assert await scene.label("W_BOX") == "white box"
    assert await scene.classes_of("W_BOX", direct=True) == ["Box"]
    assert sorted(await scene.instances_of("Box")) == ["B_BOX", "W_BOX"]
    assert await scene.superclasses_of("Box", direct=True) == ["Container"]
    assert "Box" in await scene.subclasses_of("Container")
    assert Similarity("isOn", "TABLE") in await scene.similarities("W_BOX", "B_BOX")
    assert await scene.differences("W_BOX", "B_BOX") == [
        Difference("hasColor", {"W_BOX": ("white",), "B_BOX": ("black",)})
    ]
    assert (await scene.discriminate(["W_BOX", "B_BOX"])).complete == ("hasColor",)
    assert await scene.consistency() == Consistency(consistent=True)
    assert "W_BOX isAt TABLE" in await scene.facts()
    assert "W_BOX isAt TABLE" not in await scene.facts(inferred=False)


async def test_sparql_and_graph(scene: AsyncKnowledgeClient) -> None:
    oro = "http://kb.openrobots.org#"
    assert (await scene.sparql(f"ASK {{ <{oro}W_BOX> <{oro}isAt> <{oro}TABLE> }}"))["boolean"]
    assert "oro:isOn oro:TABLE" in await scene.graph()


async def test_history_and_find_at(kb: AsyncKnowledgeClient) -> None:
    before = time.time()
    number = (await kb.add(["W_BOX isOn TABLE"], lifespan=60)).number
    await kb.remove(["W_BOX isOn TABLE"])

    entries = await kb.history(about="W_BOX")

    assert (entries[0].revision, entries[0].change) == (number, ChangeKind.ADDED)
    assert entries[-1].change is ChangeKind.REMOVED
    expires = entries[0].expires_at
    assert expires is not None
    assert before + 59 < expires < before + 70
    assert await kb.find_at(entries[0].time, "W_BOX isAt ?w") == [{"w": "TABLE"}]
    assert await kb.find("W_BOX isAt ?w") == []


async def test_models_and_views(kb: AsyncKnowledgeClient, server_kb: KnowledgeBase) -> None:
    assert await kb.create_model("PATRICK") is True
    assert await kb.models() == ["myself", "PATRICK"]
    patrick = kb.model("PATRICK")

    await patrick.add(["W_BOX isOn TABLE"])

    assert server_kb.check(["W_BOX isOn TABLE"], model="PATRICK")
    assert await kb.find("?x isOn TABLE") == []
    both = await kb.model("myself", "PATRICK").add(["B_BOX isOn TABLE"])
    assert set(both.changes) == {"myself", "PATRICK"}

    await kb.delete_model("PATRICK")

    assert await kb.models() == ["myself"]
    health = await kb.health()
    assert isinstance(health, Health)
    assert health.models == 1


async def test_errors_map(kb: AsyncKnowledgeClient) -> None:
    with pytest.raises(UnknownModel) as unknown:
        await kb.model("NOBODY").find("?x isOn TABLE")
    assert (unknown.value.status, unknown.value.kind) == (404, "unknown_model")
    assert unknown.value.detail["model"] == "NOBODY"

    with pytest.raises(ParseError) as bad:
        await kb.add(["W_BOX isOn"])
    assert bad.value.status == 400
    assert bad.value.detail["statement"] == "W_BOX isOn"

    with pytest.raises(UnknownTerm):
        await kb.label("NOTHING")


async def test_closing_leaves_a_given_http_client_open(http: httpx.AsyncClient) -> None:
    kb = AsyncKnowledgeClient(http=http)
    await kb.close()

    with pytest.raises(TransportError, match="closed"):
        await kb.models()
    assert (await http.get("/models")).status_code == 200


async def test_an_unreachable_server_is_a_transport_error() -> None:
    async with AsyncKnowledgeClient("http://127.0.0.1:1", timeout=2) as kb:
        with pytest.raises(TransportError):
            await kb.health()
