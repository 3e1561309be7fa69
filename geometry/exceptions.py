"""The geometry worker's errors: a branch of the project's one hierarchy
(:mod:`contracts.errors`), so every wire layer answers them at their class's status.

    OroError
    └── BadRequest
        └── GeometryError          bad perception input
            ├── InvalidFrame       a frame names an unknown entity, has NaN or infinite
            │                      coordinates, a non-unit quaternion, a time going back:
            │                      the frame is rejected whole, the state untouched
            ├── InvalidScenario    a scenario file is malformed (names the file, the line
            │                      where YAML gives one, and the field)
            ├── InvalidShape       a mesh file cannot be read, a box has a non-positive size
            └── InvalidAction      a simulated action cannot be done (an unknown agent or
                                   object, not within reach, not held, not a container, the
                                   robot walking): names the agent, the action and the field
                                   of the request; nothing is changed
"""

from __future__ import annotations

from contracts.errors import BadRequest


class GeometryError(BadRequest):
    kind = "geometry_error"


class InvalidFrame(GeometryError):
    kind = "invalid_frame"


class InvalidScenario(GeometryError):
    kind = "invalid_scenario"


class InvalidShape(GeometryError):
    kind = "invalid_shape"


class InvalidAction(GeometryError):
    """A simulated action (:mod:`geometry.simulation.actions`) refused: ``agent`` who was to act,
    ``action`` its kind (``go_to``, ``pick``, ``throw``), ``field`` the part of the request at
    fault (``agent``, ``action``, ``object`` or ``target``); all three are in ``detail`` too."""

    kind = "invalid_action"

    def __init__(self, message: str, *, agent: str, action: str, field: str) -> None:
        super().__init__(message, agent=agent, action=action, field=field)
        self.agent = agent
        self.action = action
        self.field = field
