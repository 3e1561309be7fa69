"""The real server on a loopback socket (``live_server``, from the API tests' fixtures)."""

from __future__ import annotations

from tests.api.conftest import LiveServer, app, live_server, server_kb, server_settings

__all__ = ["LiveServer", "app", "live_server", "server_kb", "server_settings"]
