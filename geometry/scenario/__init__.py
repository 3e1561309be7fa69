"""Scenario files: a scene and a story in YAML, read into the frames the worker takes."""
