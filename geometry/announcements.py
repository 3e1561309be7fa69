"""Announcements: the robot tells an agent where an object is, and who comes to believe what.

``inform`` / ``contradict`` make the listener believe the robot's position of the object
(:func:`geometry.beliefs.tell`, at depth 1). Said aloud, they change more than the listener's
beliefs: who hears it learns it too, and each knows the others heard. The audience of an
announcement is the listener and, unless it is *private*, every other agent present (in the
robot's area: the worker's world) whose body is within ``settings.hearing_m`` of the robot's.
The robot, who speaks, and its audience make the announcement's group, and the announcement is
common knowledge in it (public announcement logic's rule, over Algorithm 2's variables):

- every chain whose agents are all in the group comes to believe the robot's position of the
  object: Patrick, told, believes it (``PATRICK``); he believes the robot does
  (``PATRICK~ROBOT``, it said so); Bob, who heard, believes it (``BOB``), believes Patrick does
  (``BOB~PATRICK``), and believes Patrick believes he heard (``BOB~PATRICK~BOB``);
- every other chain is left as it was: told in private, Patrick learns it and believes the robot
  knows, but Bob believes Patrick believes what he did before (``BOB~PATRICK``), and Patrick
  believes Bob believes what he did (``PATRICK~BOB``).

A chain's new belief follows :func:`~geometry.beliefs.tell`'s rule at every depth: present (every
agent of it present), it shares the robot's position (:data:`~geometry.beliefs.SHARED`: it
follows later moves it notices); away, it holds the robot's current pose as its distinct
position, as if it had left just now. The object becomes one the chain has seen. A chain only
comes to hold a belief its parent chain holds at the same moment (the parent is in the group
too), so information still flows inward only.

Pure, like :func:`~geometry.nested_beliefs.update_chains`: the same inputs give the same
outputs, ``previous`` is not modified.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

from contracts.chains import Chain
from geometry.beliefs import told_beliefs
from geometry.exceptions import GeometryError
from geometry.nested_beliefs import ChainBeliefs, chains_of
from geometry.settings import GeometrySettings
from geometry.transforms import distance
from geometry.types import BeliefState, Scene, World

__all__ = ["Announcement", "announce", "audience_of"]


@dataclass(frozen=True, slots=True)
class Announcement:
    """What an announcement changed: every chain's beliefs after it, the audience (the
    listener and who overheard), and the chains told, in :func:`chains_of`'s order."""

    state: ChainBeliefs
    audience: frozenset[str]
    told: tuple[Chain, ...]


def audience_of(
    listener: str, world: World, scene: Scene, settings: GeometrySettings, private: bool
) -> frozenset[str]:
    """Who hears the robot tell ``listener``: he, and (unless ``private``) every other agent
    present in ``world`` within ``settings.hearing_m`` of the robot (none if the robot is not
    in ``world``)."""
    if private or scene.robot not in world.agents:
        return frozenset({listener})
    speaker = world.agents[scene.robot].body.position
    return frozenset(
        {listener}
        | {
            agent
            for agent, state in world.agents.items()
            if agent != scene.robot
            and agent in scene.agents
            and state.present
            and distance(state.body.position, speaker) <= settings.hearing_m
        }
    )


def announce(
    previous: ChainBeliefs,
    listener: str,
    obj: str,
    world: World,
    scene: Scene,
    *,
    depth: int,
    private: bool = False,
    settings: GeometrySettings | None = None,
) -> Announcement:
    """The robot tells ``listener`` its position of ``obj``, in public or in ``private`` (see
    the module's docstring), every chain up to ``depth`` agents considered.

    :raises GeometryError: ``listener`` is the robot or no agent of the scene, ``obj`` is no
        movable object of the scene, or the robot does not know where it is
    """
    if listener == scene.robot:
        raise GeometryError(f"{listener!r} is the robot: it tells, it is not told")
    if listener not in scene.agents:
        raise GeometryError(f"no beliefs for agent {listener!r}: no agent of the scene")
    entity = scene.entities.get(obj)
    if entity is None or not entity.movable:
        raise GeometryError(f"{obj!r} is not a movable object of the scene")
    if obj not in world.objects:
        raise GeometryError(f"the robot does not know where {obj!r} is: nothing to tell")
    audience = audience_of(listener, world, scene, settings or GeometrySettings(), private)
    group: Collection[str] = audience | {scene.robot}
    told = tuple(
        chain for chain in chains_of(scene, depth) if chain and all(a in group for a in chain)
    )
    first = dict(previous.first.agents)
    deeper = dict(previous.deeper)
    for chain in told:
        after = told_beliefs(previous.of(chain, scene), obj, world)
        if len(chain) == 1:
            first[chain[0]] = after
        else:
            deeper[chain] = after
    state = ChainBeliefs(first=BeliefState(agents=first), deeper=deeper)
    return Announcement(state, audience, told)
