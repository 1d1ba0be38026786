#!/usr/bin/env bash
# The main job: install varistiff and reproduce the paper's figures and claims.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check -e .
varistiff reproduce --out "${1:-reproduce-out}"
