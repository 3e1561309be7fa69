"""The wire: FastAPI REST, the W3C SPARQL 1.1 protocol per model, websocket events.

Thin: it translates and validates; :class:`oro_server.kb.KnowledgeBase` decides.
"""

from api.app import create_app

__all__ = ["create_app"]
