#!/usr/bin/env bash
# Build the documentation site (Sphinx + MyST + numpydoc) into docs/_build/html/, with
# warnings as errors. The API reference comes from the docstrings, the parameter reference
# from every node's PARAMETERS table. Needs the workspace (scripts/setup.sh).
#   scripts/docs.sh            # then open docs/_build/html/index.html
set -euo pipefail
if [[ "${1:-}" == -h || "${1:-}" == --help ]]; then
    sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
    exit 0
fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -z "${AMENT_PREFIX_PATH:-}" ]]; then
    # shellcheck disable=SC1091
    source "$ROOT/scripts/env.sh"
fi
cd "$ROOT"
python -m sphinx -b html -q -W --keep-going -d docs/_build/doctrees docs docs/_build/html
echo "[docs] docs/_build/html/index.html"
