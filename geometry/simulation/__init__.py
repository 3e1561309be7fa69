"""Simulated actions in scenario mode: what perception would report when an agent acts."""
