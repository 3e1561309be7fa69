"""``oro demo``: the whole system on a paper scenario, end to end (see :mod:`demo.run`).

The composition root: the one package that puts the server, the geometry worker and the
clients (dialogue, planner, executive) together; nothing imports it."""
