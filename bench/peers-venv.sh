#!/usr/bin/env bash
# Creates (once) the Python venv with the peer libraries, and prints its python.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv-peers"
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import casadi, extremitypathfinder, shapely, yaml" 2>/dev/null; then
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install -q casadi extremitypathfinder shapely pyyaml matplotlib >&2
fi
echo "$venv/bin/python"
