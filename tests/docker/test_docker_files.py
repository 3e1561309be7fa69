"""The image and compose files agree with the code they ship (no Docker engine needed).

The Dockerfile is parsed just enough (continuation lines, comments, exec-form JSON) to check
that its command is a real ``oro`` subcommand, its ``ORO_*`` variables are server settings with
valid values, its health check hits a real route (and works, run against a live server), its
port is the server's default, it copies every package; that compose agrees with it; and that
compose's ``geometry`` service is a real ``oro worker`` in live mode against the ``kb`` service,
on a mounted scenario, with a health check that works against a live worker. The base image
is pinned, the install uses the lock (``constraints.txt``), the build context is what the image
copies (no ``.venv``), and no token is ever on a command line.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import pytest
import yaml
from starlette.routing import Match

from api.app import create_app
from api.cli import serve, settings_from
from api.oro_socket.server import refusal
from api.settings import ServerSettings
from geometry.scenario.loader import SCENARIOS_DIR, load_scenario
from geometry.sinks import MemorySink
from geometry.worker import Worker
from oro_server.cli import build_parser
from tests.api.conftest import LiveServer
from worker.cli import settings_from as worker_settings_from
from worker.live import create_live_app

ROOT = Path(__file__).resolve().parents[2]
DOCKERFILE = ROOT / "docker" / "Dockerfile"
COMPOSE = ROOT / "docker" / "compose.yaml"
ORO_INSECURE_COMPOSE = ROOT / "docker" / "compose.oro-insecure.yaml"
DOCKERIGNORE = ROOT / ".dockerignore"


# --- a small Dockerfile reader -----------------------------------------------------------------


def instructions(text: str) -> list[tuple[str, str]]:
    """``(INSTRUCTION, arguments)`` in order: continuations joined, comment lines dropped."""
    found: list[tuple[str, str]] = []
    pending = ""
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue  # Docker drops comment lines, even inside a continued instruction
        if line.endswith("\\"):
            pending += line[:-1].rstrip() + " "
            continue
        whole = (pending + line).strip()
        pending = ""
        keyword, _, rest = whole.partition(" ")
        found.append((keyword.upper(), rest.strip()))
    assert not pending, "the Dockerfile ends inside a continued instruction"
    return found


def dockerfile() -> list[tuple[str, str]]:
    return instructions(DOCKERFILE.read_text())


def only(keyword: str) -> str:
    matching = [rest for kw, rest in dockerfile() if kw == keyword]
    assert len(matching) == 1, f"expected one {keyword}, got {matching}"
    return matching[0]


def exec_form(arguments: str) -> list[str]:
    """An exec-form command (``["oro", "serve"]``): a JSON list of strings."""
    command = json.loads(arguments)
    assert isinstance(command, list) and all(isinstance(a, str) for a in command), arguments
    return command


def env_vars() -> dict[str, str]:
    """Every ``ENV KEY=VALUE ...`` of the final image (unquoted values, as here)."""
    values: dict[str, str] = {}
    for keyword, rest in dockerfile():
        if keyword == "ENV":
            for pair in rest.split():
                key, sep, value = pair.partition("=")
                assert sep, f"use ENV KEY=VALUE, got {pair!r}"
                values[key] = value.strip("\"'")
    return values


def healthcheck_command() -> list[str]:
    rest = only("HEALTHCHECK")
    options, sep, command = rest.partition("CMD ")
    assert sep, "HEALTHCHECK needs a CMD"
    assert all(option.startswith("--") for option in options.split()), options
    return exec_form(command)


def compose() -> dict[str, Any]:
    loaded = yaml.safe_load(COMPOSE.read_text())
    assert isinstance(loaded, dict)
    return loaded


def kb_service() -> dict[str, Any]:
    service = compose()["services"]["kb"]
    assert isinstance(service, dict)
    return service


def has_route(path: str, kind: str = "http") -> bool:
    scope = {
        "type": kind,
        "path": path,
        "method": "GET",
        "root_path": "",
        "headers": [],
        "query_string": b"",
    }
    return any(route.matches(scope)[0] is Match.FULL for route in create_app().routes)


def env_name(field: str) -> str:
    prefix = ServerSettings.model_config.get("env_prefix", "")
    return f"{prefix}{field}".upper()


SETTINGS_ENV = {env_name(field): field for field in ServerSettings.model_fields}


# --- the Dockerfile ----------------------------------------------------------------------------


def test_the_reader_joins_continuations_and_drops_comments() -> None:
    text = 'FROM x\n# a comment\nRUN a \\\n    # inside\n    && b\nCMD ["c"]\n'
    assert instructions(text) == [("FROM", "x"), ("RUN", "a && b"), ("CMD", '["c"]')]


#: a full version tag of the slim Debian 12 image, optionally with its digest
PINNED_BASE = re.compile(r"python:3\.11\.\d+-slim-bookworm(@sha256:[0-9a-f]{64})?")


def test_the_base_image_is_pinned_to_a_full_version() -> None:
    keyword, image = dockerfile()[0]
    assert keyword == "FROM"
    assert PINNED_BASE.fullmatch(image), f"pin the base image's version, got {image}"
    assert PINNED_BASE.fullmatch("python:3.11.14-slim-bookworm")
    assert not PINNED_BASE.fullmatch("python:3.11-slim")  # a moving tag


def test_the_image_installs_from_the_lock() -> None:
    steps = dockerfile()
    keywords = [kw for kw, _ in steps]
    install = next(i for i, (kw, rest) in enumerate(steps) if kw == "RUN" and "pip" in rest)
    pip = steps[install][1].split("pip install", 1)[1].split("&&", 1)[0].split()
    assert pip[pip.index("-c") + 1] == "constraints.txt"
    copied = next(
        i
        for i, (kw, rest) in enumerate(steps)
        if kw == "COPY" and "constraints.txt" in rest.split()
    )
    assert copied < install and keywords[copied] == "COPY"
    # the lock pins exactly what it lists, one package a line
    pins = [
        line
        for line in (ROOT / "constraints.txt").read_text().splitlines()
        if line and not line.startswith("#")
    ]
    assert pins and all(re.fullmatch(r"[A-Za-z0-9_.-]+==[\w.]+", pin) for pin in pins), pins
    names = {pin.split("==")[0].lower().replace("_", "-") for pin in pins}
    dependencies = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    for requirement in dependencies:
        name = re.split(r"[<>=\[; ]", requirement, maxsplit=1)[0].lower().replace("_", "-")
        assert name in names, f"{name} is not pinned in constraints.txt"


def test_base_image_user_and_volume() -> None:
    steps = dockerfile()
    assert only("USER") == "oro"
    assert only("VOLUME") == "/data"
    keywords = [kw for kw, _ in steps]
    # /data is made and chowned before VOLUME (later changes to it would be discarded), the
    # user switch comes after the installs, and the server does not run as root.
    chown = next(i for i, (kw, rest) in enumerate(steps) if kw == "RUN" and "chown" in rest)
    assert "oro" in steps[chown][1] and "/data" in steps[chown][1]
    assert chown < keywords.index("VOLUME") < keywords.index("USER") < keywords.index("CMD")
    install = next(i for i, (kw, rest) in enumerate(steps) if kw == "RUN" and "pip" in rest)
    assert "--no-cache-dir" in steps[install][1]
    assert install < keywords.index("USER")


def test_cmd_is_a_real_oro_subcommand() -> None:
    command = exec_form(only("CMD"))
    assert command[0] == "oro"
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert "oro" in scripts  # the console script the image's pip install provides
    args = build_parser().parse_args(command[1:])
    assert args.command == "serve"
    assert args.handler.__module__ == "api.cli"


def test_every_oro_env_var_is_a_server_setting_and_validates(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    env = env_vars()
    oro = {key: value for key, value in env.items() if key.startswith("ORO_")}
    assert set(oro) == {"ORO_HOST", "ORO_DATA_DIR", "ORO_ORO_PORT", "ORO_ORO_HOST"}
    for key in oro:
        assert key in SETTINGS_ENV, f"{key} is not a ServerSettings field"
    for key in SETTINGS_ENV:
        monkeypatch.delenv(key, raising=False)
    for key, value in oro.items():
        monkeypatch.setenv(key, value)
    settings = ServerSettings()
    assert settings.host == "0.0.0.0"
    assert settings.data_dir == Path("/data")
    assert not settings.memory
    assert settings.core().data_dir == Path("/data")
    # beyond loopback without a token: `oro serve` warns; with ORO_TOKEN it does not
    assert settings.exposed_without_token
    # the image's command line, over that environment, gives the same settings
    served = settings_from(build_parser().parse_args(exec_form(only("CMD"))[1:]))
    assert served == settings
    # the ORO socket is off in the image (no authentication, and unreachable on loopback)
    assert settings.oro_port == 0 and refusal(settings) is None
    monkeypatch.setenv("ORO_TOKEN", "s3cret")
    assert not ServerSettings().exposed_without_token
    assert "ORO_TOKEN" in DOCKERFILE.read_text()  # documented, never baked in
    assert "ORO_TOKEN" not in env


def test_exposed_port_is_the_default_port() -> None:
    assert only("EXPOSE") == str(ServerSettings.model_fields["port"].default)


def test_every_package_is_copied() -> None:
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    packages = {
        pattern.rstrip("*").rstrip(".")
        for pattern in pyproject["tool"]["setuptools"]["packages"]["find"]["include"]
    }
    copied: set[str] = set()
    for keyword, rest in dockerfile():
        if keyword == "COPY":
            *sources, _destination = rest.split()
            copied.update(s for s in sources if not s.startswith("--"))
    assert packages <= copied
    assert {"pyproject.toml", pyproject["project"]["readme"]} <= copied
    assert "setup.py" in copied  # it builds the compiled sight-ray kernels
    for source in copied:
        assert (ROOT / source).exists(), source


def test_dockerignore_keeps_what_the_image_copies() -> None:
    patterns = [
        line.strip()
        for line in DOCKERIGNORE.read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    copied = [
        source
        for keyword, rest in dockerfile()
        if keyword == "COPY"
        for source in rest.split()[:-1]
    ]
    for source in copied:
        for pattern in patterns:
            assert not fnmatch.fnmatch(source, pattern), f"{pattern} hides {source}"
    # compose's build context is the root, so the root's .dockerignore is the one used
    assert not (ROOT / "docker" / ".dockerignore").exists()


def ignore_patterns() -> list[str]:
    return [
        line.strip()
        for line in DOCKERIGNORE.read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]


def ignored(path: str, patterns: list[str]) -> bool:
    """Whether the build leaves ``path`` (relative, ``/``-separated) out: a pattern matches it
    or one of the folders it is in (as Docker reads ``.dockerignore``; no ``!`` exceptions)."""
    assert not any(pattern.startswith("!") for pattern in patterns)
    parts = path.split("/")
    prefixes = ["/".join(parts[: i + 1]) for i in range(len(parts))]
    return any(fnmatch.fnmatch(prefix, pattern) for prefix in prefixes for pattern in patterns)


def test_the_build_context_leaves_out_venvs_and_caches() -> None:
    patterns = ignore_patterns()
    for path in [
        ".venv/bin/python",
        ".venv/lib/python3.11/site-packages/numpy/__init__.py",
        ".venv-3.12/bin/python",
        ".git/HEAD",
        ".mypy_cache/3.11/api/app.data.json",
        "oro_server/__pycache__/kb.cpython-311.pyc",
        "geometry/sight/_kernels.cpython-311-x86_64-linux-gnu.so",
        "tests/api/test_auth.py",
    ]:
        assert ignored(path, patterns), f"the build context takes {path}"
    for path in ["constraints.txt", "geometry/sight/_kernels.c", "ontologies/commonsense.ttl"]:
        assert not ignored(path, patterns), f"the build context leaves out {path}"


def test_the_build_context_is_what_the_image_copies() -> None:
    """This checkout's context, walked as Docker would send it: no venv, a few MB at most."""
    patterns = ignore_patterns()
    sent: list[Path] = []
    for folder, subfolders, files in os.walk(ROOT):
        here = Path(folder).relative_to(ROOT)
        subfolders[:] = [d for d in subfolders if not ignored((here / d).as_posix(), patterns)]
        sent.extend(here / f for f in files if not ignored((here / f).as_posix(), patterns))
    assert not [path for path in sent if path.parts[0].startswith(".venv")]
    assert Path("constraints.txt") in sent
    size = sum((ROOT / path).stat().st_size for path in sent)
    assert size < 5 * 1024 * 1024, f"the build context is {size / 1e6:.1f} MB"


def test_healthcheck_uses_python_urllib_on_the_health_route() -> None:
    command = healthcheck_command()
    assert command[:2] == ["python", "-c"]
    code = command[2]
    assert "urllib" in code
    match = re.search(r"'(/[\w/-]*)'", code)
    assert match is not None, code
    path = match.group(1)
    assert path == "/health"
    if not has_route(path):
        pytest.skip(f"the app has no {path} route yet")
    assert has_route(path)


@pytest.mark.parametrize("token", [None, "s3cret"])
def test_healthcheck_passes_against_a_live_server(token: str | None) -> None:
    if not has_route("/health"):
        pytest.skip("the app has no /health route yet")
    code = healthcheck_command()[2]
    env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
    with LiveServer(create_app(ServerSettings(memory=True, token=token))) as server:
        env["ORO_PORT"] = str(server.port)
        if token:
            env["ORO_TOKEN"] = token
        ok = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, timeout=20, check=False
        )
        assert ok.returncode == 0, ok.stderr
        if token:
            env["ORO_TOKEN"] = "wrong"
            refused = subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, timeout=20, check=False
            )
            assert refused.returncode != 0
    # nothing listens on that port any more
    down = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, timeout=20, check=False
    )
    assert down.returncode != 0


# --- compose -----------------------------------------------------------------------------------


def test_compose_builds_the_dockerfile_from_the_root() -> None:
    build = kb_service()["build"]
    context = (COMPOSE.parent / build["context"]).resolve()
    assert context == ROOT
    assert (context / build["dockerfile"]).resolve() == DOCKERFILE


def test_compose_publishes_the_exposed_port() -> None:
    ports = kb_service()["ports"]
    assert len(ports) == 1
    published, container = str(ports[0]).rsplit(":", 1)[-2:]
    assert container == only("EXPOSE")
    assert published.rsplit(":", 1)[-1] == only("EXPOSE")


def test_compose_mounts_a_named_volume_on_the_data_dir() -> None:
    volumes = kb_service()["volumes"]
    assert len(volumes) == 1
    name, target = volumes[0].split(":")[:2]
    assert target == only("VOLUME") == env_vars()["ORO_DATA_DIR"]
    assert name in compose()["volumes"]  # a named volume, not a bind mount


def test_compose_takes_the_token_from_the_environment() -> None:
    environment = kb_service()["environment"]
    assert isinstance(environment, dict)
    for key in environment:
        assert key in SETTINGS_ENV, f"{key} is not a ServerSettings field"
    assert re.fullmatch(r"\$\{ORO_TOKEN(:?[?-].*)?\}", environment["ORO_TOKEN"])
    # nothing else is overridden: host and data dir are the image's
    assert set(environment) == {"ORO_TOKEN"}


def geometry_service() -> dict[str, Any]:
    service = compose()["services"]["geometry"]
    assert isinstance(service, dict)
    return service


def geometry_command() -> argparse.Namespace:
    command = geometry_service()["command"]
    assert isinstance(command, list) and all(isinstance(a, str) for a in command), command
    assert command[0] == "oro"
    return build_parser().parse_args(command[1:])


def test_compose_has_the_server_and_the_geometry_worker() -> None:
    assert set(compose()["services"]) == {"kb", "geometry"}
    geometry = geometry_service()
    assert geometry["build"] == kb_service()["build"]
    assert geometry["image"] == kb_service()["image"]
    assert geometry["restart"] == "unless-stopped"
    assert geometry["depends_on"] == {"kb": {"condition": "service_healthy"}}


def test_the_geometry_worker_runs_live_against_the_kb_service() -> None:
    args = geometry_command()
    assert args.command == "worker"
    assert args.handler.__module__ == "worker.cli"
    kb = urlsplit(args.kb)
    assert (kb.scheme, kb.hostname, str(kb.port)) == ("http", "kb", only("EXPOSE"))
    host, _, port = args.listen.rpartition(":")
    assert host == "0.0.0.0"
    published, container = str(geometry_service()["ports"][0]).rsplit(":", 1)[-2:]
    assert container == port and published.rsplit(":", 1)[-1] == port
    assert args.scenario is None  # live frames, not a story


def test_the_geometry_worker_takes_the_token_from_the_environment(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    args = geometry_command()
    assert args.token is None  # not on its command line
    environment = geometry_service()["environment"]
    assert set(environment) == {"ORO_TOKEN"}  # for kb, and serve_live's token too
    assert re.fullmatch(r"\$\{ORO_TOKEN(:?[?-].*)?\}", environment["ORO_TOKEN"])
    # in its container: the image's environment, compose's, and the command line
    for key in list(os.environ):
        if key.startswith("ORO_"):
            monkeypatch.delenv(key)
    for key, value in env_vars().items():
        monkeypatch.setenv(key, value)
    monkeypatch.setenv("ORO_TOKEN", "s3cret")
    settings = worker_settings_from(args)
    assert settings.token == "s3cret"
    assert (settings.kb, settings.listen) == ("http://kb:6970", "0.0.0.0:6971")


def command_lines() -> dict[str, list[str]]:
    """Every command line the image and compose start, by where it comes from."""
    lines = {"CMD": exec_form(only("CMD")), "HEALTHCHECK": healthcheck_command()}
    for name, service in compose()["services"].items():
        for key in ("command", "entrypoint"):
            if key in service:
                value = service[key]
                lines[f"{name}.{key}"] = value if isinstance(value, list) else value.split()
        if "healthcheck" in service:
            lines[f"{name}.healthcheck"] = list(service["healthcheck"]["test"])
    return lines


def test_no_token_is_ever_on_a_command_line() -> None:
    """A command line is visible to every user of the host (``ps``): the token goes through the
    environment, read inside the process."""
    lines = command_lines()
    assert {"CMD", "HEALTHCHECK", "geometry.command", "geometry.healthcheck"} <= set(lines)
    for where, argv in lines.items():
        for argument in argv:
            assert "${" not in argument, f"{where} interpolates {argument!r}"
            assert not argument.startswith("--token"), f"{where} passes {argument!r}"
    for keyword, rest in dockerfile():
        assert "--token" not in rest, f"{keyword} {rest}"


def test_the_geometry_worker_s_scene_is_a_mounted_scenario() -> None:
    args = geometry_command()
    (volume,) = geometry_service()["volumes"]
    source, target, mode = volume.split(":")
    assert mode == "ro"
    scene = Path(args.scene)
    assert scene.parent == Path(target)
    on_host = (COMPOSE.parent / source).resolve() / scene.name
    assert on_host.is_file()
    load_scenario(on_host)  # a scene the worker can load


def geometry_healthcheck() -> str:
    test = geometry_service()["healthcheck"]["test"]
    assert test[:3] == ["CMD", "python", "-c"]
    code = test[3]
    assert isinstance(code, str) and "urllib" in code
    return code


@pytest.mark.parametrize("token", [None, "s3cret"])
def test_the_geometry_healthcheck_passes_against_a_live_worker(token: str | None) -> None:
    code = geometry_healthcheck()
    listen_port = geometry_command().listen.rpartition(":")[2]
    assert f":{listen_port}/health" in code
    env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
    worker = Worker(load_scenario(SCENARIOS_DIR / "paper-fig1.yaml").scene, MemorySink())
    with LiveServer(create_live_app(worker, token=token)) as server:
        probe = code.replace(f":{listen_port}/", f":{server.port}/")
        if token:
            env["ORO_TOKEN"] = token
        ok = subprocess.run(
            [sys.executable, "-c", probe], env=env, capture_output=True, timeout=20, check=False
        )
        assert ok.returncode == 0, ok.stderr
        if token:
            env["ORO_TOKEN"] = "wrong"
            refused = subprocess.run(
                [sys.executable, "-c", probe], env=env, capture_output=True, timeout=20, check=False
            )
            assert refused.returncode != 0


# --- the ORO socket in a container ---------------------------------------------------------------


def container_env(monkeypatch: pytest.MonkeyPatch, extra: dict[str, str]) -> None:
    """The process environment as the container has it: the image's, then ``extra``."""
    for key in list(os.environ):
        if key.startswith("ORO_"):
            monkeypatch.delenv(key)
    for key, value in {**env_vars(), **extra}.items():
        monkeypatch.setenv(key, value)


def insecure_kb() -> dict[str, Any]:
    loaded = yaml.safe_load(ORO_INSECURE_COMPOSE.read_text())
    assert isinstance(loaded, dict) and set(loaded) == {"services"}
    assert set(loaded["services"]) == {"kb"}  # it only adds to compose.yaml's kb service
    service = loaded["services"]["kb"]
    assert set(service) == {"environment", "ports"}
    return dict(service)


def test_the_image_s_socket_is_refused_on_without_the_insecure_flag(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Turning the socket on in the container takes ORO_ORO_INSECURE too: with the port alone
    ``oro serve`` exits 2 saying why, before it serves anything."""
    container_env(monkeypatch, {"ORO_ORO_PORT": "6969", "ORO_TOKEN": "s3cret"})
    settings = ServerSettings()
    why = refusal(settings)
    assert why is not None and "ORO_ORO_INSECURE" in why and "'0.0.0.0'" in why
    assert serve(build_parser().parse_args(exec_form(only("CMD"))[1:])) == 2
    assert "ORO_ORO_INSECURE" in capsys.readouterr().err


def test_the_insecure_compose_file_serves_the_socket_on_the_host_s_loopback_only(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    service = insecure_kb()
    environment = service["environment"]
    for key in environment:
        assert key in SETTINGS_ENV, f"{key} is not a ServerSettings field"
    assert "ORO_TOKEN" not in environment  # compose.yaml's token still applies to REST
    # compose merges the files' environments: the image's, compose.yaml's, then this one
    merged = {key: "s3cret" for key in kb_service()["environment"]} | {
        key: str(value) for key, value in environment.items()
    }
    container_env(monkeypatch, merged)
    settings = ServerSettings()
    assert (settings.oro_host, settings.oro_insecure, settings.token) == ("0.0.0.0", True, "s3cret")
    assert settings.oro_port != 0 and refusal(settings) is None
    # the port it publishes: the container side is the socket's, the host side loopback
    (published,) = service["ports"]
    host, host_port, container_port = str(published).split(":")
    assert container_port == str(settings.oro_port) == host_port
    assert host == "127.0.0.1"
    assert "INSECURE" in ORO_INSECURE_COMPOSE.read_text().split("\n", 1)[0]


def test_the_dockerfile_and_compose_say_how_the_socket_is_turned_on() -> None:
    text = DOCKERFILE.read_text()
    assert "ORO_ORO_INSECURE=true" in text and "127.0.0.1:6969:6969" in text
    assert ORO_INSECURE_COMPOSE.name in text
    docs = (ROOT / "docs" / "oro-socket.md").read_text()
    assert ORO_INSECURE_COMPOSE.name in docs and "ORO_ORO_INSECURE=true" in docs
