#!/usr/bin/env bash
# The project's one check: installs what the tests need into a venv (.venv, or $ORO_VENV), pinned
# by constraints.txt, then ruff, mypy (strict) and pytest. CI (.ci/run) and developers run this.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${ORO_VENV:-.venv}
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
# shellcheck disable=SC1091
. "$venv/bin/activate"
# (the build's own setuptools is pinned in pyproject.toml)
python -m pip install --quiet --disable-pip-version-check -c constraints.txt -e '.[test]'
# the viewer's browser tests drive Debian's Chromium (Playwright downloads no browser here)
if ! command -v chromium >/dev/null && command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    apt-get update -qq && apt-get install -y -qq chromium >/dev/null ||
        echo "scripts/test.sh: chromium did not install: the browser tests will skip" >&2
fi
python -m ruff check .
python -m ruff format --check .
python -m mypy
python -m pytest "$@"
