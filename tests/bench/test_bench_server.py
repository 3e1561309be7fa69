"""The server benchmark runs in its quick configuration and prints its table (timings unchecked)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from bench import server
from bench._table import Summary

ROOT = Path(__file__).resolve().parents[2]

ROWS = {"0a", "0b", "1", "2", "3", "4", "5", "6a", "6b", "7a", "7b", "8a", "8b", "8c"}


def _rows(report: str) -> dict[str, list[str]]:
    """The table's data rows by row number, each as its stripped cells."""
    rows: dict[str, list[str]] = {}
    for line in report.splitlines():
        if not line.startswith("| ") or line.startswith("| # "):
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert cells[0] not in rows, f"row {cells[0]} twice"
        rows[cells[0]] = cells
    return rows


def test_quick_run_prints_one_table_with_every_row() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "bench.server", "--quick"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=90,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("oro-shoes server benchmark (quick run")
    assert lines[1].startswith("machine: ") and "CPUs" in lines[1]
    assert lines[2].startswith("reference: 2M Python additions ")  # the machine's speed
    assert lines[3].startswith("caveat: ") and "shares the" in lines[3]
    assert sum(line.startswith("| # ") for line in lines) == 1  # one table
    header = next(line for line in lines if line.startswith("| # "))
    columns = ("p50", "p99", "rounds/s", "server CPU", "client CPU", "CPU after cut", "target")
    for column in (*columns, "status"):
        assert column in header
    rows = _rows(done.stdout)
    assert set(rows) == ROWS
    for number in ROWS - {"0a", "0b"}:
        assert rows[number][-1] in {"ok", "MISSED"}, rows[number]
    for number in ("6a", "6b"):
        assert rows[number][6].replace(",", "").isdigit()  # rounds/s
    assert rows["7a"][10] == rows["7b"][10] == "p99 ≤ 5 ms"
    assert "1,000 others on TABLE" in rows["7b"][1]
    for number, heavy in (("8a", 0), ("8b", 4), ("8c", 16)):  # the starvation rows
        assert f"{heavy} heavy clients" in rows[number][1]
        assert rows[number][9].endswith(" %")  # the CPU rate after the last cut
        assert rows[number][10] == "p99 ≤ 1000 ms"
    assert "oro-server (Java): add 22 ms, find 29 ms, 105 rounds/s" in done.stdout
    assert "KnowledgeCore: add 49 ms, find 7 ms, 8.3 rounds/s" in done.stdout


def test_quick_config_is_small_and_the_flag_selects_it() -> None:
    quick = server.parse_args(["--quick"])
    assert quick.quick and quick.samples < server.Config().samples
    assert not server.parse_args([]).quick
    with pytest.raises(SystemExit):
        server.parse_args(["--nope"])


def test_status_follows_the_named_percentile_or_the_rate() -> None:
    s = Summary(n=3, p50=0.5e-3, p99=6e-3, mean=1e-3)
    assert server.Row("1", "add", "myself", s, None, server.ADD_TARGET).status == "ok"
    on_p99 = server.Row("7", "event", "myself", s, None, server.EVENT_P99_TARGET, on_p99=True)
    assert on_p99.status == "MISSED"
    assert on_p99.target_text == "p99 ≤ 5 ms"
    slow = server.Row("6a", "rounds", "myself", s, None, rate=999.0, rate_target=1_000.0)
    assert slow.status == "MISSED"
    assert slow.target_text == "≥ 1,000 rounds/s"
    assert server.Row("0a", "floor", "—", s, None).status == "—"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_server_cpu_is_read_from_proc() -> None:
    me = server.Server("127.0.0.1", 1, os.getpid())
    _, per_op = me.cpu_per_op(10, lambda: sum(i * i for i in range(200_000)))
    assert per_op.server is not None and per_op.server >= 0
    # this very process is both the "server" and the load generator here: both saw the work
    assert per_op.client > 0
    assert server.Server("127.0.0.1", 1, 2**22 + 1).cpu_seconds() is None  # no such process
