"""The ``oro`` command line, run in-process."""

from __future__ import annotations

from pathlib import Path

import pytest

from oro_server.cli import main


def test_check_ontology_reports_the_bundled_vocabulary(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check-ontology"]) == 0
    out = capsys.readouterr().out
    assert "commonsense.ttl" in out
    assert "15 classes" in out


def test_check_ontology_names_a_broken_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    broken = tmp_path / "broken.ttl"
    broken.write_text("@prefix : <http://x#> .\n:a :b .\n")
    assert main(["check-ontology", str(broken)]) == 2
    err = capsys.readouterr().err
    assert "broken.ttl" in err
    assert "line 2" in err


def test_tour_shows_patricks_false_belief(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tour", "--memory"]) == 0
    out = capsys.readouterr().out
    final = out.split("(c)")[1]
    robot, rest = final.split("PATRICK:")
    patrick = rest.split("BOB:")[0]
    assert "W_BOX isNextTo ?where    -> PINK_TRASHBIN" in robot
    assert "W_BOX isNextTo ?where    -> GREY_BOX" in patrick


def test_tour_keeps_its_data_in_the_given_directory(tmp_path: Path) -> None:
    assert main(["tour", "--data-dir", str(tmp_path / "kb")]) == 0
    assert any((tmp_path / "kb").iterdir())
