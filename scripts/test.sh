#!/usr/bin/env bash
# The project's one check: installs what the tests need, then ruff, mypy (strict) and pytest.
# CI (.ci/run) and developers run exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check -e '.[test]'
python3 -m ruff check .
python3 -m ruff format --check .
python3 -m mypy
python3 -m pytest "$@"
