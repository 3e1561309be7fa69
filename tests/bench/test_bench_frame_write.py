"""bench.frame_write: the write path's bench runs, and its check tells a changed run apart."""

from __future__ import annotations

import gzip
import io
import json
from pathlib import Path

from bench.frame_write import main

SMALL = ["--case", "the paper's size", "--frames", "2"]


def test_a_run_checked_against_its_own_dump_differs_nowhere(tmp_path: Path) -> None:
    dump = tmp_path / "facts.json.gz"
    out = io.StringIO()
    assert main([*SMALL, "--dump", str(dump)], out) == 0
    assert "the paper's size, depth 1, durable" in out.getvalue()
    checked = io.StringIO()
    assert main([*SMALL, "--check", str(dump)], checked) == 0
    assert "differing 0" in checked.getvalue()


def test_a_model_holding_other_facts_is_reported(tmp_path: Path) -> None:
    dump = tmp_path / "facts.json.gz"
    assert main([*SMALL, "--store", "memory", "--dump", str(dump)], io.StringIO()) == 0
    with gzip.open(dump, "rt", encoding="utf-8") as f:
        record = json.load(f)
    state = record["frames"][-1]["state"]
    model = sorted(state)[0]
    state[model][1] = "0:changed"  # its inferred facts, as another run would have left them
    with gzip.open(dump, "wt", encoding="utf-8") as f:
        json.dump(record, f)
    checked = io.StringIO()
    assert main([*SMALL, "--store", "memory", "--check", str(dump)], checked) == 1
    assert f"frame {len(record['frames']) - 1}: state differs" in checked.getvalue()
    assert "differing 1" in checked.getvalue()
