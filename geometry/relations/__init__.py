"""Symbolic facts: spatial relations between boxes, facts relative to an agent, and each agent's
facts from its own view."""
