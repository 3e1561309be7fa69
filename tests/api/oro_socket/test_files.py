"""``load`` and ``save`` over the socket: only inside the directory the operator names."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest

from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase
from oro_server.ontology import parse_rdf_file
from tests.api.oro_socket.conftest import Live, RawClient, serve


@pytest.fixture
def files(tmp_path: Path) -> Path:
    folder = tmp_path / "kb-files"
    folder.mkdir()
    (folder / "scene.ttl").write_text(
        '@prefix : <http://kb.openrobots.org#> .\n:ball :isOn :table ; :hasColor "red" .\n'
    )
    return folder


@pytest.fixture
def with_files(files: Path, server_kb: KnowledgeBase) -> Iterator[Live]:
    yield from serve(ServerSettings(memory=True, oro_files_dir=files), server_kb)


def test_load_adds_a_file_s_triples_to_the_models(with_files: Live) -> None:
    client = RawClient(with_files.oro_port)
    assert client.call("load", '"scene.ttl"', '["BOB"]') == ["ok"]
    rows = json.loads(client.call("find", '["ball ?p ?o"]', "null", '["BOB"]')[1])
    assert {"p": "hasColor", "o": "red"} in rows and {"p": "isOn", "o": "table"} in rows
    assert json.loads(client.call("exist", '["ball isOn table"]')[1]) is False  # BOB's only
    client.close()


def test_save_writes_each_model_as_rdf_xml(with_files: Live, files: Path) -> None:
    client = RawClient(with_files.oro_port)
    client.call("update", '["cup isOn shelf"]')
    assert client.call("save", '"out"', '"robot"') == ["ok"]
    saved = parse_rdf_file(files / "out" / "robot-myself.rdf")
    assert any(str(o).endswith("#shelf>") for _, _, o in saved)
    client.close()


@pytest.mark.parametrize("name", ['"../escape.ttl"', '"/etc/hostname"'])
def test_a_path_out_of_the_directory_is_refused(with_files: Live, name: str) -> None:
    client = RawClient(with_files.oro_port)
    reply = client.call("load", name)
    assert reply[0] == "error" and "outside the server's files directory" in reply[2]
    client.close()


def test_without_a_directory_load_and_save_are_refused(raw: RawClient) -> None:
    for request in (("load", '"scene.ttl"'), ("save",)):
        reply = raw.call(*request)
        assert reply[0] == "error" and "ORO_ORO_FILES_DIR" in reply[2]
