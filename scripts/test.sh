#!/usr/bin/env bash
# The test command: sets up (or checks) the workspace, then runs the whole test suite.
#   scripts/test.sh                 # everything
#   scripts/test.sh tests/unit -x   # extra arguments go to pytest
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
cd "$ROOT"
set +e
python -m pytest "${@:-tests}"
code=$?
set -e
if [[ $code == 5 ]]; then
    echo "[test] ERROR: pytest collected no tests" >&2
fi
exit $code
