"""The README, followed literally: its commands are the ones that work, every snippet runs as
written and gives what its comments say.

In a ```python block, a line ``EXPRESSION  # VALUE`` or ``EXPRESSION  # VALUE: why`` (VALUE a
Python literal) is a check: the expression's value equals VALUE (a list in any order: the order
of results is not promised). Every other line just runs. The HTTP snippet runs against the
README's own command, ``oro serve --scenario paper-fig1`` (in memory, on a free loopback port),
whose start-up lines are checked against the ones the README shows.
"""

from __future__ import annotations

import ast
import os
import queue
import re
import subprocess
import sys
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest

from geometry.sight.kernels import KERNELS

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: where the README's snippets expect the server
README_URL = "http://127.0.0.1:6970"
#: how long the README's server may take to start (the replay included), seconds
START_TIMEOUT_S = 120.0


@dataclass(frozen=True)
class Block:
    language: str
    text: str
    #: the README's line number of the block's first line of text
    line: int


def blocks() -> list[Block]:
    text = README.read_text(encoding="utf-8")
    found = []
    for match in re.finditer(r"^```(\w*)\n(.*?)^```$", text, flags=re.MULTILINE | re.DOTALL):
        line = text.count("\n", 0, match.start(2)) + 1
        found.append(Block(match.group(1), match.group(2), line))
    return found


def python_block(marker: str) -> Block:
    (block,) = [b for b in blocks() if b.language == "python" and marker in b.text]
    return block


def command_block(predicate: str) -> str:
    (block,) = [b for b in blocks() if not b.language and b.text.lstrip().startswith(predicate)]
    return block.text.strip()


# -- the checks -------------------------------------------------------------------------------

_NO_VALUE = object()


def promised(comment: str) -> object:
    """The literal a comment starts with (up to a colon, or the whole comment), if any."""
    cuts = [i for i, char in enumerate(comment) if char == ":"] + [len(comment)]
    for cut in cuts:
        try:
            return ast.literal_eval(comment[:cut].strip())
        except (ValueError, SyntaxError):
            continue
    return _NO_VALUE


def is_expression(code: str) -> bool:
    try:
        ast.parse(code, mode="eval")
    except SyntaxError:
        return False
    return True


def with_checks(block: Block) -> tuple[str, int]:
    """The block's code, each ``EXPRESSION  # VALUE`` line made a call of ``__expect__``; and
    how many there are."""
    lines = []
    checks = 0
    for offset, line in enumerate(block.text.splitlines()):
        code, sep, comment = line.partition("  # ")
        value = promised(comment) if sep else _NO_VALUE
        if value is not _NO_VALUE and is_expression(code.strip()):
            indent = code[: len(code) - len(code.lstrip())]
            lines.append(f"{indent}__expect__({code.strip()}, {value!r}, {block.line + offset})")
            checks += 1
        else:
            lines.append(line)
    return "\n".join(lines) + "\n", checks


def expect(value: object, promise: object, line: int) -> None:
    where = f"README.md:{line}: got {value!r}, its comment says {promise!r}"
    if isinstance(value, list) and isinstance(promise, list):
        assert sorted(map(repr, value)) == sorted(map(repr, promise)), where
    else:
        assert value == promise, where


def run(code: str) -> dict[str, object]:
    namespace: dict[str, object] = {"__name__": "readme", "__expect__": expect}
    exec(compile(code, str(README), "exec"), namespace)
    return namespace


def test_a_check_fails_when_the_comment_is_wrong() -> None:
    block = Block("python", "x = [1, 2]\nx  # [2, 1]: any order\nlen(x)  # 3\n", 10)
    code, checks = with_checks(block)
    assert checks == 2
    with pytest.raises(AssertionError, match=r"README.md:12: got 2, its comment says 3"):
        run(code)


def test_only_literal_comments_on_expressions_are_checks() -> None:
    assert promised("True: Box ⊑ Container") is True
    assert promised("[{'x': 'W_BOX'}]: inferred") == [{"x": "W_BOX"}]
    assert promised("({'x': 'MUG'},): the new match") == ({"x": "MUG"},)
    assert promised("Patrick's beliefs") is _NO_VALUE
    assert promised("functional: replaced") is _NO_VALUE
    code, checks = with_checks(Block("python", "kb = f(None)  # None: in memory\n", 1))
    assert checks == 0 and "__expect__" not in code


# -- the commands -----------------------------------------------------------------------------


def setup_command() -> str:
    return command_block("python3 -m venv")


def test_the_setup_command_installs_into_a_venv_from_the_lock() -> None:
    steps = [step.strip() for step in setup_command().split("&&")]
    assert steps == [
        "python3 -m venv .venv",
        ". .venv/bin/activate",
        "pip install -c constraints.txt -e .",
        "oro serve --scenario paper-fig1",
    ]
    assert (ROOT / "constraints.txt").is_file()


def test_the_test_command_is_what_ci_runs() -> None:
    assert command_block("bash") == "bash scripts/test.sh"
    ci = [
        line.strip()
        for line in (ROOT / ".ci" / "run").read_text().splitlines()
        if line.strip() and not line.lstrip().startswith("#")
    ]
    assert ci[-1] == "bash scripts/test.sh"
    assert "-c constraints.txt" in (ROOT / "scripts" / "test.sh").read_text()


# -- the README's server ----------------------------------------------------------------------


@dataclass(frozen=True)
class Served:
    url: str
    #: what it printed once it listened
    lines: list[str]


@pytest.fixture(scope="module")
def readme_server() -> Iterator[Served]:
    """The set-up command's ``oro serve ...``, in memory, on a free loopback port."""
    serve = setup_command().split("&&")[-1].split()
    assert serve[:2] == ["oro", "serve"]
    script = Path(sys.executable).with_name("oro")
    oro = [str(script)] if script.exists() else [sys.executable, "-m", "oro_server.cli"]
    env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
    process = subprocess.Popen(
        [*oro, *serve[1:], "--memory", "--port", "0", "--oro-port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )
    output: queue.Queue[str | None] = queue.Queue()

    def read() -> None:
        assert process.stdout is not None
        for line in process.stdout:
            output.put(line.rstrip("\n"))
        output.put(None)

    threading.Thread(target=read, daemon=True).start()
    lines: list[str] = []
    try:
        while not (lines and lines[-1].startswith("oro: API docs: ")):
            line = output.get(timeout=START_TIMEOUT_S)
            assert line is not None, "oro serve stopped:\n" + "\n".join(lines)
            lines.append(line)
        match = re.fullmatch(
            r"oro: serving on (http://127\.0\.0\.1:\d+) \(data: memory\)", lines[0]
        )
        assert match, lines
        yield Served(match.group(1), lines)
    finally:
        process.terminate()
        process.wait(timeout=30)


def test_the_server_says_what_it_serves(readme_server: Served) -> None:
    url = readme_server.url
    lines = readme_server.lines
    assert lines[1] == (
        "oro: replayed paper-fig1 into the models (4 steps, 8 frames; Algorithm 2, each human's"
        " own beliefs)"
    )
    assert lines[2].startswith("oro: models: ")
    assert set(lines[2].removeprefix("oro: models: ").split(", ")) == {
        "myself",
        "BOB",
        "PATRICK",
        "BOB~PATRICK",
        "BOB~ROBOT",
        "PATRICK~BOB",
        "PATRICK~ROBOT",
    }
    assert f"{url}/geometry/frames" in lines[3] and f"{url}/geometry/state" in lines[3]
    assert lines[3].endswith(f"(sight kernels: {KERNELS})")
    assert lines[4] == f"oro: viewer: {url}/viewer/"
    assert lines[5] == f"oro: API docs: {url}/docs"
    # and it serves what it says
    assert httpx.get(f"{url}/docs", timeout=30).status_code == 200
    state = httpx.get(f"{url}/geometry/state", timeout=30)
    assert state.status_code == 200 and state.json()["frames"] == 8


def test_the_readme_shows_the_start_up_lines_it_prints(readme_server: Served) -> None:
    shown = command_block("oro: serving on").replace(README_URL, readme_server.url).splitlines()
    printed = readme_server.lines
    assert len(shown) == len(printed)
    for said, real in zip(shown, printed, strict=True):
        if said.startswith("oro: serving on "):
            assert said.split(" (data: ")[0] == real.split(" (data: ")[0]
        elif said.startswith("oro: models: "):
            assert set(said.split(": ", 1)[1].split(", ")) == set(
                real.split(": ", 1)[1].split(", ")
            )
        else:
            assert said == real


def test_the_http_snippet_runs_against_the_readme_s_server(readme_server: Served) -> None:
    block = python_block("KnowledgeClient(")
    assert README_URL in block.text
    code, checks = with_checks(block)
    assert checks >= 7
    run(code.replace(README_URL, readme_server.url))


def test_the_in_process_snippet_runs() -> None:
    code, checks = with_checks(python_block("KnowledgeBase("))
    assert checks >= 9
    run(code)


def test_every_python_snippet_is_run() -> None:
    snippets = [b for b in blocks() if b.language == "python"]
    run_here = {python_block("KnowledgeClient(").line, python_block("KnowledgeBase(").line}
    assert {b.line for b in snippets} == run_here
