#!/usr/bin/env bash
# Regenerates the README's results (between <!-- results:begin --> and <!-- results:end -->) and
# its pictures (docs/images/) from runs, so no figure there is typed by hand:
#   - `quadstep bench --planner all --seeds 1,2,3,4,5` (exact terrain) and `quadstep bench
#     --planner all --map sensed --seeds 1,2,3`: their bench.md tables (both planners);
#   - `quadstep demo`: the stepping stones on the sensed map, its top views and, under a display
#     (xvfb-run), a rendered frame.
# About 6 minutes on 2 cores. Usage: scripts/update-readme-results.sh [BUILD_DIR]
set -euo pipefail
BUILD=${1:-build}
cd "$(dirname "$0")/.."
Q="$BUILD/bin/quadstep"
OUT=out/readme
rm -rf "$OUT"
"$Q" bench --planner all --seeds 1,2,3,4,5 --out "$OUT/exact" > "$OUT.exact.log" || true
"$Q" bench --planner all --map sensed --seeds 1,2,3 --out "$OUT/sensed" > "$OUT.sensed.log" || true
if command -v xvfb-run >/dev/null 2>&1; then
  xvfb-run -a -s "-screen 0 1280x720x24" "$Q" demo --out "$OUT/demo" > "$OUT.demo.log"
else
  "$Q" demo --out "$OUT/demo" > "$OUT.demo.log"
fi
mkdir -p docs/images
cp "$OUT/demo/top_view_sensed.png" docs/images/stones_top_view.png
cp "$OUT/demo/top_view.png" docs/images/stones_top_view_exact.png
frames=("$OUT"/demo/frames/frame_*.png)
if [ -e "${frames[0]}" ]; then cp "${frames[$(( ${#frames[@]} / 2 ))]}" docs/images/stones_frame.png; fi
# The tables, spliced between the markers (through a temporary file, renamed when complete).
{
  sed '/<!-- results:begin -->/q' README.md
  cat "$OUT/exact/bench.md"
  echo
  cat "$OUT/sensed/bench.md"
  sed -n '/<!-- results:end -->/,$p' README.md
} > README.md.tmp
mv README.md.tmp README.md
echo "README results and docs/images updated from $OUT/"
