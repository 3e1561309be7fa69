"""The REST routers, one module per concern; :data:`ROUTERS` is what the app mounts."""

from __future__ import annotations

from fastapi import APIRouter

ROUTERS: list[APIRouter] = []
