"""The framing, without a socket: requests cut from any split of the bytes, bounded, and
replies that stay one line of JSON each."""

from __future__ import annotations

import json

from api.oro_socket import framing
from api.oro_socket.framing import BadFrame, FrameProblem, FrameReader, Request


def reader(max_request_bytes: int = 1000, max_line_bytes: int = 100) -> FrameReader:
    return FrameReader(max_request_bytes, max_line_bytes)


def test_requests_come_out_whatever_the_split_of_the_bytes() -> None:
    data = b'find\n["?x isOn table"]\n#end#\nversion\n#end#'
    for cut in range(len(data) + 1):
        frames = reader()
        out = frames.feed(data[:cut]) + frames.feed(data[cut:])
        assert out == [Request("find", ('["?x isOn table"]',)), Request("version", ())], cut
        assert not frames.holds_partial


def test_blank_lines_and_whitespace_around_lines_are_dropped() -> None:
    frames = reader()
    assert frames.feed(b'  update \r\n\r\n ["a b c"] \r\n\n#end#') == [
        Request("update", ('["a b c"]',))
    ]


def test_a_request_over_the_size_limit_is_one_bad_frame_and_the_next_one_reads() -> None:
    frames = reader(max_request_bytes=50)
    out = frames.feed(b"update\n" + b"x" * 40)
    out += frames.feed(b"\n" + b"y" * 40)  # past the limit now: discarded as it comes
    out += frames.feed(b"\n#end")
    out += frames.feed(b"#version\n#end#")
    assert len(out) == 2
    bad = out[0]
    assert isinstance(bad, BadFrame)
    assert bad.problem is FrameProblem.TOO_LARGE and bad.method == "update"
    assert out[1] == Request("version", ())


def test_a_line_over_the_limit_is_one_bad_frame() -> None:
    frames = reader(max_line_bytes=10)
    [bad, good] = frames.feed(b"find\n" + b"z" * 11 + b"\n#end#hello\n#end#")
    assert isinstance(bad, BadFrame) and bad.problem is FrameProblem.LINE_TOO_LONG
    assert good == Request("hello", ())


def test_bytes_that_are_not_utf8_and_a_first_line_that_is_no_name() -> None:
    frames = reader()
    [not_text, no_name, empty] = frames.feed(b"find\n\xff\xfe\n#end#\x00\x01\n#end#  \n#end#")
    assert isinstance(not_text, BadFrame) and not_text.problem is FrameProblem.NOT_TEXT
    assert not_text.method == "find"
    assert isinstance(no_name, BadFrame) and no_name.problem is FrameProblem.NO_METHOD
    assert isinstance(empty, BadFrame) and empty.problem is FrameProblem.NO_METHOD


def test_a_dropped_partial_request_is_answered_once() -> None:
    frames = reader()
    assert frames.feed(b"update\n[") == []
    assert frames.holds_partial
    stalled = frames.drop_partial("stalled")
    assert stalled == BadFrame(FrameProblem.STALLED, "stalled", "update")
    assert frames.drop_partial("again") is None
    assert frames.feed(b"version\n#end#") == [Request("version", ())]


def test_a_reply_is_one_line_of_json_without_a_terminator_in_it() -> None:
    value = [{"t": "a #end# b\nc", "n": 1.5, "s": "\ud800"}]
    message = framing.ok(value)
    head, line, end = message.split(b"\n", 2)
    assert head == b"ok" and end == b"#end#\n"
    assert b"#" not in line
    assert json.loads(line) == value
    assert framing.ok() == b"ok\n#end#\n"
    assert framing.error("kberror", "one\ntwo #end#").count(b"#end#") == 1
    assert framing.event("evt_1", [{"o": "x"}]) == b'event\nevt_1\n[{"o": "x"}]\n#end#\n'
