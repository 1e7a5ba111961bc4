#!/usr/bin/env bash
# make demo: the main scenario. Runs HyQ on every built-in terrain and prints the table.
set -euo pipefail
BUILD=${1:-build}
cd "$(dirname "$0")/.."
exec "$BUILD/bin/quadstep" demo --out out/demo
