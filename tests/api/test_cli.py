"""``oro serve`` on the command line: what it refuses before it binds anything."""

from __future__ import annotations

from pathlib import Path

import pytest

from api.cli import serve, settings_from, startup_lines
from api.settings import ServerSettings
from oro_server.cli import build_parser, main


def test_a_data_dir_that_cannot_hold_the_store_is_exit_1_with_the_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    not_a_dir = tmp_path / "a-file"
    not_a_dir.write_text("")
    args = build_parser().parse_args(["serve", "--data-dir", str(not_a_dir), "--port", "1"])
    assert serve(args) == 1
    err = capsys.readouterr().err
    assert "oro serve: cannot open the store" in err and str(not_a_dir) in err


def test_without_a_scenario_the_start_up_lines_name_the_models_and_the_docs() -> None:
    assert startup_lines(ServerSettings(memory=True), 6970, ["myself"]) == [
        "oro: serving on http://127.0.0.1:6970 (data: memory)",
        "oro: models: myself",
        "oro: viewer: http://127.0.0.1:6970/viewer/",
        "oro: API docs: http://127.0.0.1:6970/docs",
    ]


def test_the_start_up_lines_say_the_docs_need_the_token_and_bracket_ipv6() -> None:
    settings = ServerSettings(memory=True, host="::1", token="s3cret")
    lines = startup_lines(settings, 7000, ["myself", "PATRICK"])
    assert lines[0] == "oro: serving on http://[::1]:7000 (data: memory)"
    assert lines[1] == "oro: models: myself, PATRICK"
    assert lines[-2] == "oro: viewer: http://[::1]:7000/viewer/ (it asks for the token)"
    assert lines[-1] == "oro: API docs: http://[::1]:7000/docs (with the token)"


def test_the_history_retention_comes_from_the_flag_over_the_environment(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("ORO_HISTORY_RETENTION_S", "600")
    from_env = settings_from(build_parser().parse_args(["serve", "--memory"]))
    from_flag = settings_from(
        build_parser().parse_args(["serve", "--memory", "--history-retention", "90"])
    )

    assert from_env.core().history_retention_s == 600.0
    assert from_flag.core().history_retention_s == 90.0
    monkeypatch.delenv("ORO_HISTORY_RETENTION_S")
    assert settings_from(build_parser().parse_args(["serve"])).core().history_retention_s is None


@pytest.mark.parametrize("seconds", ["0", "-1", "nan", "inf", "soon"])
def test_a_history_retention_that_is_not_a_positive_time_is_refused_by_name(
    seconds: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exited:
        build_parser().parse_args(["serve", "--history-retention", seconds])

    assert exited.value.code == 2
    assert "--history-retention" in capsys.readouterr().err


SCENARIO = """\
entities:
  - id: TABLE
    class: Table
    shape: {box: [1.6, 0.8, 0.75]}
    pose: {position: [0, 0, 0.375]}
    facts: {FACT}
agents:
  - {id: ROBOT, class: Robot, body: [0, 1.2, 0.65]}
steps:
  - name: start
"""


@pytest.mark.parametrize(
    ("fact", "reason"),
    [
        ("{hasColor: " + "w" * 20_000 + "}", "more than the limit of 10000"),
        ("{nope:hasColor: white}", "unknown prefix 'nope'"),
    ],
    ids=["too long", "unknown prefix"],
)
def test_a_scenario_fact_the_knowledge_base_refuses_is_exit_2_before_start_up(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], fact: str, reason: str
) -> None:
    path = tmp_path / "facts.yaml"
    path.write_text(SCENARIO.replace("{FACT}", fact), encoding="utf-8")
    args = build_parser().parse_args(["serve", "--memory", "--port", "1", "--scenario", str(path)])
    assert serve(args) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"oro serve: --scenario: {path}: entities[0].facts: ")
    assert reason in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("variable", "value", "named"),
    [
        ("ORO_BELIEF_DEPTH", "9", "belief_depth (ORO_BELIEF_DEPTH)"),
        ("ORO_HISTORY_RETENTION_S", "-1", "history_retention_s (ORO_HISTORY_RETENTION_S)"),
        ("ORO_PORT", "http", "port (ORO_PORT)"),
    ],
)
def test_a_setting_refused_from_the_environment_is_named_without_a_traceback(
    variable: str,
    value: str,
    named: str,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setenv(variable, value)

    assert main(["serve", "--memory"]) == 2

    err = capsys.readouterr().err
    assert err.startswith(f"oro serve: {named}: ")
    assert repr(value) in err
    assert "Traceback" not in err
