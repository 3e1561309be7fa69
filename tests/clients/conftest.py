"""The wire fixtures of ``tests/api`` (the real app in-process, and on a loopback socket), and
the scene the client tests share."""

from __future__ import annotations

from typing import Final

from tests.api.conftest import (  # noqa: F401 -- fixtures, used by name
    app,
    client,
    live_server,
    server_kb,
    server_settings,
)

#: The robot's scene: two boxes on a table, a trashbin, two humans.
SCENE: Final = [
    "PATRICK rdf:type Human",
    "TABLE rdf:type Table",
    "W_BOX rdf:type Box",
    'W_BOX hasColor "white"',
    'W_BOX rdfs:label "white box"@en',
    "W_BOX isOn TABLE",
    "B_BOX rdf:type Box",
    'B_BOX hasColor "black"',
    "B_BOX isOn TABLE",
    "PINK_TRASHBIN rdf:type Trashbin",
]
