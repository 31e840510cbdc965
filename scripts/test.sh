#!/usr/bin/env bash
# The test command: sets up (or checks) the workspace, then runs the whole test suite.
#   scripts/test.sh                 # everything
#   scripts/test.sh tests/unit -x   # extra arguments go to pytest (lint runs either way)
set -euo pipefail
if [[ "${1:-}" == -h || "${1:-}" == --help ]]; then
    sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
    exit 0
fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
cd "$ROOT"
# Lint first (a second each): style, formatting and the package layers (pyproject.toml).
echo "[test] ruff check, ruff format --check, lint-imports"
ruff check --quiet . || { echo "[test] ERROR: ruff check found problems" >&2; exit 1; }
ruff format --check --quiet . || { echo "[test] ERROR: files need 'ruff format'" >&2; exit 1; }
lint-imports --no-cache > "$ROOT/log/lint-imports.txt" 2>&1 || {
    cat "$ROOT/log/lint-imports.txt"; echo "[test] ERROR: an import breaks a layer" >&2; exit 1; }
grep -E "^Contracts:" "$ROOT/log/lint-imports.txt" | sed 's/^/[test] lint-imports: /'
echo "[test] docs: sphinx -W (scripts/docs.sh)"
bash "$ROOT/scripts/docs.sh" > "$ROOT/log/docs.txt" 2>&1 || {
    cat "$ROOT/log/docs.txt"; echo "[test] ERROR: the documentation does not build cleanly" >&2; exit 1; }
set +e
python -m pytest "${@:-tests}"
code=$?
set -e
if [[ $code == 5 ]]; then
    echo "[test] ERROR: pytest collected no tests" >&2
fi
exit $code
