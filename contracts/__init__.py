"""What every part of the project agrees on, and imports from here: the error root (each class
with its HTTP status and its wire ``kind``), the error body, the shared enums, the limits, and
the geometric facts the worker hands to the models.

This package imports nothing else of ours, and nothing but the standard library: the core
(``oro_server``), the wire (``api``), the geometry worker (``geometry``) and the client
(``clients``) all take these definitions from it, so none of them is defined twice.
"""
