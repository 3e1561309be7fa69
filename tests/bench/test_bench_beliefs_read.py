"""The beliefs-read benchmark runs quick and prints its table: one request a read, each way."""

from __future__ import annotations

import io

from bench import beliefs_read


def test_quick_run_prints_a_row_per_rate_and_way_one_request_a_read() -> None:
    out = io.StringIO()

    assert beliefs_read.main(["--quick", "--reads", "2"], out=out) == 0

    lines = out.getvalue().splitlines()
    assert lines[1].startswith("machine: ") and "httpx" in lines[1]
    assert lines[2].startswith("reference: ")
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in lines[5:]]
    assert [(r[0], r[2]) for r in rows] == [
        (rate, way) for rate in ("0", "30") for way in ("one request", "one by one")
    ]
    for rate, frames, way, snapshots, given_up, requests, *times in rows:
        assert int(snapshots) + int(given_up) == 2
        assert (int(frames) > 0) == (rate != "0")
        if way == "one request":
            assert (snapshots, given_up, requests) == ("2", "0", "1.0")
            assert all(t.endswith("ms") or t.endswith("µs") for t in times)
        elif rate == "0":  # nothing moves: the first read of the finds stands
            assert (snapshots, requests) == ("2", "14.0")
