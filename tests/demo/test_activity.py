"""``oro demo`` posts what it says and does to its server's activity log (``/activity``), where
the viewer shows it: the story's steps, the dialogue, the plan and each step executed, in the
order the demo's own log prints them; and its log starts with the viewer's link."""

from __future__ import annotations

from clients.activity import ActivityClient, LoggedEntry
from demo.run import run_demo
from demo.script import demo_script


def test_fig1_s_story_dialogue_plan_and_steps_are_in_the_activity_log() -> None:
    lines: list[str] = []
    logged: list[LoggedEntry] = []
    served: list[str] = []

    def read(url: str) -> None:
        served.append(url)
        with ActivityClient(url) as log:
            logged.extend(log.read())

    result = run_demo(demo_script("paper-fig1"), out=lines.append, on_served=read)

    assert f"viewer: {served[0]}/viewer/ (while the demo runs)" in lines
    kinds = [entry.kind for entry in logged]
    stories = [entry.text.split(":")[0] for entry in logged if entry.kind == "story"]
    assert stories == [name for name, _ in result.story]
    said = [(entry.who, entry.to, entry.text) for entry in logged if entry.kind == "said"]
    question, reply = result.replies[-1]
    assert (question.speaker, "ROBOT", question.text) in said
    assert ("ROBOT", question.speaker, reply.text) in said
    unasked = result.utterances[0]
    assert ("ROBOT", unasked.to, unasked.text) in said
    assert result.plan is not None
    assert next(e.text for e in logged if e.kind == "plan") == result.plan.render()
    assert result.report is not None
    steps = [(e.who, e.text) for e in logged if e.kind == "step"]
    assert steps == [(o.action.agent, str(o).strip()) for o in result.report.outcomes]
    # in the order they happened: the story, the dialogue, the plan, its steps
    answered = next(i for i, e in enumerate(logged) if e.text == reply.text)
    assert kinds.index("story") < answered < kinds.index("plan") < kinds.index("step")
    assert [e.number for e in logged] == list(range(1, len(logged) + 1))
