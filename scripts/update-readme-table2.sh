#!/usr/bin/env bash
# Puts the Table II comparison of a `quadstep report` run into the README (between
# <!-- table2:begin --> and <!-- table2:end -->): the command it ran, its summary line and its
# "Table II, ours vs the paper" section, taken from REPORT_DIR/report.md, so no figure there is
# typed by hand. Usage: scripts/update-readme-table2.sh REPORT_DIR
#   e.g. xvfb-run -a -s "-screen 0 1280x720x24" build/bin/quadstep report --seeds 1..20 --out out/report
#        scripts/update-readme-table2.sh out/report
set -euo pipefail
REPORT=${1:?usage: $0 REPORT_DIR}
cd "$(dirname "$0")/.."
MD="$REPORT/report.md"
[ -f "$MD" ] || { echo "$0: $MD: no such file (run quadstep report first)" >&2; exit 2; }
{
  sed '/<!-- table2:begin -->/q' README.md
  # The command and run count (the report's first paragraph), then the section itself.
  sed -n '3p' "$MD"
  echo
  awk '/^## Table II, ours vs the paper/{on=1; next} on && /^## /{exit} on' "$MD"
  sed -n '/<!-- table2:end -->/,$p' README.md
} > README.md.tmp
mv README.md.tmp README.md
echo "README Table II updated from $MD"
