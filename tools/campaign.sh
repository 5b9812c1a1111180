#!/usr/bin/env bash
# The training campaign: start | status | snapshot [--stop] [--check] | stop  (see
# python/stairdog/campaign.py). Uses ./.venv (scripts/test or the README's set-up makes it).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
exec "$PY" -m stairdog.campaign "$@"
