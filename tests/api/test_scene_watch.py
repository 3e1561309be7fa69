"""The scene watch's moments over a story at depth 2: each frame's lacks of belief, folded from
what changed, are those walking every (believer, object) pair of every frame gives, and an
earlier moment of the timeline stays as it was."""

from __future__ import annotations

import itertools
from dataclasses import replace

from api.scene_watch import Moment, SceneWatch
from contracts.chains import Chain
from geometry.belief_trail import believed_by, believers, movable_objects, unknown_pairs
from geometry.nested_beliefs import ChainBeliefs
from geometry.scenario.loader import paper_scenario
from geometry.settings import GeometrySettings
from geometry.sinks import MemorySink
from geometry.types import Pose
from geometry.worker import Worker


def _walked(moments: list[Moment]) -> dict[tuple[Chain, str], Pose]:
    """The last moment's unknown pairs at the last pose believed, walking every pair of every
    moment (:func:`believed_by`, the definition)."""
    last: dict[tuple[Chain, str], Pose] = {}
    for m in moments:
        for chain, beliefs in believers(m.beliefs, m.scene, m.deeper):
            for obj in movable_objects(m.scene):
                pose = believed_by(chain, beliefs, m.world, obj).pose
                if pose is not None:
                    last[chain, obj] = pose
    end = moments[-1]
    pairs = unknown_pairs(end.beliefs, end.world, end.scene, end.deeper)
    return {pair: last[pair] for pair in pairs if pair in last}


def test_every_moment_of_a_story_has_the_lacks_of_belief_walking_every_pair_gives() -> None:
    # Fig. 2 (Patrick leaves, the boxes move, he comes back: chains diverge), then Patrick is
    # told where each box is (they reconverge), then the whole story again
    scenario = paper_scenario("paper-fig2")
    clock = itertools.count()
    watch = SceneWatch(clock=lambda: float(next(clock)))
    worker = Worker(scenario.scene, MemorySink(), settings=GeometrySettings(belief_depth=2))
    for again in range(2):
        for step in scenario.steps:
            for frame in step.frames:
                worker.process(replace(frame, time=frame.time + 100.0 * again))
                watch.observe(worker)
        for obj in movable_objects(scenario.scene):
            worker.tell("PATRICK", obj)
            watch.observe(worker)
    moments = watch.moments()
    lacks = [moment.unknown_last for moment in moments]
    assert any(any(len(chain) == 2 for chain, _ in lack) for lack in lacks)  # a chain's lack
    assert any(lacks[k] and not lacks[k + 1] for k in range(len(lacks) - 1))  # and its end
    for k in range(len(moments)):
        assert dict(moments[k].unknown_last) == _walked(moments[: k + 1]), k
    earlier = watch.at(moments[3].time)
    assert earlier is not None and dict(earlier.unknown_last) == _walked(moments[:4])
    assert dict(watch.now(worker).unknown_last) == dict(moments[-1].unknown_last)


def test_beliefs_set_since_the_last_frame_are_walked_for_now() -> None:
    scenario = paper_scenario("paper-fig2")
    watch = SceneWatch()
    worker = Worker(scenario.scene, MemorySink(), settings=GeometrySettings(belief_depth=2))
    for step in scenario.steps:
        for frame in step.frames:
            worker.process(frame)
            watch.observe(worker)
    assert watch.now(worker).unknown_last  # Patrick does not know where B_BOX is
    worker.chains = ChainBeliefs(first=worker.chains.first, deeper={})  # (not observed)
    now = watch.now(worker)
    assert dict(now.unknown_last) == {
        pair: pose for pair, pose in watch.moments()[-1].unknown_last.items() if len(pair[0]) < 2
    }
