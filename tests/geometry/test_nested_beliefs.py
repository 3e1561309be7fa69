"""Nested beliefs (:mod:`geometry.nested_beliefs`) as properties, over random stories: the
first-order chains are Algorithm 2's agents, whatever the depth; a chain whose agents were
always there and saw everything believes what the robot believes; a chain's belief is one its
parent held at some time; and the pass is pure."""

from __future__ import annotations

import copy

from hypothesis import given, settings
from hypothesis import strategies as st

from geometry.announcements import announce
from geometry.beliefs import Algorithm, initial_beliefs, tell, update_beliefs
from geometry.nested_beliefs import ChainBeliefs, chains_of, initial_chain_beliefs, update_chains
from geometry.types import AgentBeliefs, AgentState, Pose, World
from tests.geometry.test_beliefs import (
    BOB,
    MOVABLE,
    PATRICK,
    PLACES,
    ROBOT,
    SCENE,
    STANCES,
    Oracle,
    standing,
)

AGENTS = (ROBOT, PATRICK, BOB)
HUMANS = (PATRICK, BOB)
KINDS = ("leave", "stand", "move", "lose", "tell", "stay")

visibilities = st.frozensets(
    st.tuples(st.sampled_from(AGENTS), st.integers(0, 3), st.sampled_from(STANCES))
)
stories = st.lists(
    st.tuples(
        st.sampled_from(KINDS),
        st.sampled_from(HUMANS),
        st.sampled_from(MOVABLE),
        st.integers(0, 3),
    ),
    max_size=20,
)


def _step(
    kind: str, agent: str, obj: str, n: int, objects: dict[str, Pose], agents: dict[str, AgentState]
) -> None:
    if kind == "leave":
        agents[agent] = standing(0.0, present=False)
    elif kind == "stand":
        agents[agent] = standing(float(n % len(STANCES)))
    elif kind == "move":
        objects[obj] = PLACES[n]
    elif kind == "lose":
        objects.pop(obj, None)


@settings(max_examples=200, deadline=None)
@given(visible=visibilities, steps=stories, depth=st.integers(1, 3))
def test_the_first_order_chains_are_algorithm_2s_agents_at_every_depth(
    visible: frozenset[tuple[str, int, int]], steps: list[tuple[str, str, str, int]], depth: int
) -> None:
    oracle = Oracle(visible)
    objects: dict[str, Pose] = {MOVABLE[0]: PLACES[0], MOVABLE[1]: PLACES[3]}
    agents = {ROBOT: standing(0.0), PATRICK: standing(0.0), BOB: standing(1.0)}
    alone = initial_beliefs(SCENE)
    chains = initial_chain_beliefs(SCENE)
    for time, (kind, agent, obj, n) in enumerate(steps):
        _step(kind, agent, obj, n, objects, agents)
        world = World(time=float(time), objects=dict(objects), agents=dict(agents))
        if kind == "tell" and obj in world.objects:
            alone = tell(alone, agent, obj, world)
            chains = ChainBeliefs(tell(chains.first, agent, obj, world), chains.deeper)
        for algorithm in Algorithm:
            expected = update_beliefs(alone, world, SCENE, oracle, algorithm)
            snapshot = copy.deepcopy(chains)
            nested = update_chains(chains, world, SCENE, oracle, algorithm, depth=depth)
            assert chains == snapshot  # pure
            assert nested == update_chains(chains, world, SCENE, oracle, algorithm, depth=depth)
            assert nested.first == expected
            assert nested.state.first == expected.state
            first = {c[0] if c else ROBOT: v for c, v in nested.views.items() if len(c) <= 1}
            assert first == dict(expected.views)
            assert all(len(c) <= depth for c in nested.views)
            assert set(nested.state.deeper) == {c for c in chains_of(SCENE, depth) if len(c) > 1}
        alone = update_beliefs(alone, world, SCENE, oracle).state
        chains = update_chains(chains, world, SCENE, oracle, depth=depth).state


@settings(max_examples=200, deadline=None)
@given(
    visible=visibilities,
    steps=stories.map(lambda s: [step for step in s if step[0] != "lose"]),
    chain=st.sampled_from([(PATRICK,), (PATRICK, BOB), (PATRICK, ROBOT), (PATRICK, BOB, ROBOT)]),
)
def test_a_chain_whose_agents_were_there_and_saw_everything_believes_what_the_robot_does(
    visible: frozenset[tuple[str, int, int]],
    steps: list[tuple[str, str, str, int]],
    chain: tuple[str, ...],
) -> None:
    # the chain's agents see every place from every stance and never leave; Bob, when he is
    # not one of them, comes and goes, sees what the draw says
    everything = {(a, p, s) for a in chain for p in range(len(PLACES)) for s in STANCES}
    oracle = Oracle(frozenset(visible | everything))
    objects: dict[str, Pose] = {MOVABLE[0]: PLACES[0], MOVABLE[1]: PLACES[3]}
    agents = {ROBOT: standing(0.0), PATRICK: standing(0.0), BOB: standing(1.0)}
    chains = initial_chain_beliefs(SCENE)
    for time, (kind, agent, obj, n) in enumerate(steps):
        action = "stay" if kind == "leave" and agent in chain else kind
        _step(action, agent, obj, n, objects, agents)
        world = World(time=float(time), objects=dict(objects), agents=dict(agents))
        update = update_chains(chains, world, SCENE, oracle, depth=3)
        robot, view = update.views[()], update.views[chain]
        assert dict(view.placements) == dict(robot.placements)
        assert view.unknown == robot.unknown == frozenset()
        beliefs = update.state.of(chain, SCENE)
        assert all(
            b.position_known and b.distinct_position is None for b in beliefs.objects.values()
        )
        chains = update.state


def _believed(beliefs: AgentBeliefs, obj: str, world: World) -> Pose | None:
    """Where a chain believes ``obj`` is (``None``: nowhere it could say)."""
    belief = beliefs.objects.get(obj)
    if belief is None or not belief.position_known:
        return None
    if belief.distinct_position is not None:
        return belief.distinct_position
    return world.objects.get(obj)


@settings(max_examples=200, deadline=None)
@given(visible=visibilities, steps=stories)
def test_a_chains_belief_is_one_its_parent_held_at_some_time(
    visible: frozenset[tuple[str, int, int]], steps: list[tuple[str, str, str, int]]
) -> None:
    # information only flows inward: from the robot to (A), from (A) to (A, B), and so on,
    # announcements (public or private) included
    oracle = Oracle(visible)
    objects: dict[str, Pose] = {MOVABLE[0]: PLACES[0], MOVABLE[1]: PLACES[3]}
    agents = {ROBOT: standing(0.0), PATRICK: standing(0.0), BOB: standing(1.0)}
    chains = initial_chain_beliefs(SCENE)
    held: dict[tuple[tuple[str, ...], str], set[Pose]] = {}
    for time, (kind, agent, obj, n) in enumerate(steps):
        _step(kind, agent, obj, n, objects, agents)
        world = World(time=float(time), objects=dict(objects), agents=dict(agents))
        if kind == "tell" and obj in world.objects:  # in public or in private, by n
            told = announce(chains, agent, obj, world, SCENE, depth=3, private=n % 2 == 0)
            chains = told.state
        chains = update_chains(chains, world, SCENE, oracle, depth=3).state
        for chain in chains_of(SCENE, 3):
            for thing in MOVABLE:
                pose = _believed(chains.of(chain, SCENE), thing, world)
                if pose is not None:
                    held.setdefault((chain, thing), set()).add(pose)
        for chain in chains_of(SCENE, 3)[1:]:
            for thing in MOVABLE:
                pose = _believed(chains.of(chain, SCENE), thing, world)
                if pose is not None:
                    assert pose in held.get((chain[:-1], thing), set()), (chain, thing)
