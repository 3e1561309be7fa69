"""The core benchmark runs in its tiny configuration and prints its table (timings unchecked)."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from bench import core
from bench._table import Summary, Table, format_duration, machine_line, percentile, time_steps
from oro_server.grammar import parse_statements
from oro_server.ontology import load_ontology
from oro_server.tbox import CompiledTBox

ROOT = Path(__file__).resolve().parents[2]


def _rows(report: str) -> dict[str, list[list[str]]]:
    """The table's data rows by row number, each as its stripped cells."""
    rows: dict[str, list[list[str]]] = {}
    for line in report.splitlines():
        if not line.startswith("| ") or line.startswith("| # "):
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows.setdefault(cells[0], []).append(cells)
    return rows


def test_quick_run_prints_one_table_with_every_row() -> None:
    out = io.StringIO()
    assert core.main(["--quick"], out=out) == 0
    report = out.getvalue()
    lines = report.splitlines()
    assert lines[1].startswith("machine: ") and "pyoxigraph" in lines[1]
    assert lines[2].startswith("reference: 2M Python additions ")  # the machine's speed
    assert lines[3].startswith("caveat: ") and "noisy" in lines[3]
    header = next(line for line in lines if line.startswith("| # "))
    for column in ("p50", "p99", "mean", "target", "status", "owlrl/incr"):
        assert column in header
    rows = _rows(report)
    assert set(rows) == {"1", "2a", "2b", "3", "4", "5", "6a", "6b", "6c", "7"}
    for number in ("1", "2a", "2b", "3", "4", "5"):
        assert [r[2] for r in rows[number]] == ["memory", "disk"]
    assert len(rows["6a"]) == 2  # 1k and 10k
    assert len(rows["6c"]) == 2  # beside 6a, the whole-profile ontology
    assert all(cells[9] in {"ok", "MISSED"} for cells in rows["6c"])
    assert len(rows["6b"]) == 4  # 1k and 10k, both stores
    for cells in [*rows["2a"], *rows["2b"], *rows["5"]]:
        assert cells[9] in {"ok", "MISSED"}
    owlrl = rows["7"]
    assert owlrl[0][10].startswith("×")
    assert owlrl[1][9].startswith("not run")


def test_cli_runs_as_a_module() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "bench.core", "--quick", "--store", "memory", "--sizes", "1000"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    rows = _rows(done.stdout)
    assert {r[2] for r in rows["1"]} == {"memory"}
    assert len(rows["6b"]) == 1


def test_sizes_are_checked() -> None:
    with pytest.raises(SystemExit):
        core.parse_args(["--sizes", "ten"])
    assert core.parse_args(["--sizes", "10000,1000"]).sizes == (1_000, 10_000)


def test_owlrl_above_10k_needs_its_flag() -> None:
    cfg = core.Config(sizes=(100_000,))
    assert core._owlrl_skipped(100_000, cfg) == "not run (needs --owlrl-100k)"
    assert core._owlrl_skipped(100_000, core.Config(owlrl_100k=True)) == ""
    assert core._owlrl_skipped(10_000, cfg) == ""


def test_the_scene_has_exactly_five_containers() -> None:
    facts = core.scene(50)
    assert sum(f.endswith("rdf:type Box") for f in facts) == core.CONTAINERS
    assert len(core.change(3, 50)) == 5


def test_row_6c_exercises_the_profile_s_rules_and_6a_s_ontology_does_not() -> None:
    tbox = CompiledTBox.compile(load_ontology([]).triples)
    objects = core.Sizer(tbox).objects(10_000)
    asserted = parse_statements(core.scene(objects))
    cfg = core.Config.quick_config(reasoner_pairs=2, reasoner_warmup=1)
    probe = core.profile_probe(10_000)
    # every family the module's docstring names fires, or the run stops
    core._time_change(cfg, core.profile_tbox(), asserted, objects, "6c", probe)
    with pytest.raises(RuntimeError, match="BoxOnTable"):
        core._time_change(cfg, tbox, asserted, objects, "6a", probe)


# --- the shared helpers ------------------------------------------------------------------------


def test_percentiles_interpolate_between_ranks() -> None:
    samples = [4.0, 1.0, 3.0, 2.0]
    assert percentile(samples, 0) == 1.0
    assert percentile(samples, 100) == 4.0
    assert percentile(samples, 50) == 2.5
    assert percentile([7.0], 99) == 7.0
    with pytest.raises(ValueError):
        percentile([], 50)
    s = Summary.of(samples)
    assert (s.n, s.p50, s.mean) == (4, 2.5, 2.5)
    assert s.p99 == pytest.approx(3.97)


def test_durations_print_in_us_ms_or_s() -> None:
    assert format_duration(12.34e-6) == "12.3 µs"
    assert format_duration(1.234e-3) == "1.23 ms"
    assert format_duration(45.6e-3) == "45.6 ms"
    assert format_duration(2.1) == "2.10 s"
    assert format_duration(None) == "—"


def test_table_lines_up_its_columns() -> None:
    table = Table(["name", "value"], align="lr")
    table.add_row("a", 1)
    table.add_row("longer", "22.5 µs")
    lines = table.render().splitlines()
    assert len({len(line) for line in lines}) == 1
    assert lines[1].endswith(":|")
    assert lines[2] == "| a      |       1 |"
    with pytest.raises(ValueError):
        table.add_row("only one")


def test_time_steps_times_each_step_and_drops_the_warmup() -> None:
    seen: list[tuple[str, int]] = []
    first, second = time_steps(
        [lambda i: seen.append(("a", i)), lambda i: seen.append(("b", i))], samples=3, warmup=2
    )
    assert len(first) == len(second) == 3
    assert seen[:4] == [("a", 0), ("b", 0), ("a", 1), ("b", 1)]
    assert all(d >= 0 for d in first + second)
    assert machine_line(["not-a-package-xyz"]).endswith("not-a-package-xyz (not installed)")
