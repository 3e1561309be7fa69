"""The stand-alone geometry worker's process: its command line (``oro worker``), its live
perception input over HTTP and websocket, and its sink into a knowledge server over HTTP."""
