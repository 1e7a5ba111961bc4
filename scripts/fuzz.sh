#!/usr/bin/env bash
# The libFuzzer runs (issue 26 item 6; fuzz/README.md). Usage: scripts/fuzz.sh SECONDS [BUILD_DIR]
#   builds the fuzz targets with clang (ASan + UBSan + libFuzzer) in BUILD_DIR (build-fuzz),
#   writes each target's seed corpus from the repository's own inputs, and fuzzes every target
#   for SECONDS, the targets side by side on the machine's cores. Fails (exit 1) if any target
#   finds a crash, a leak, an input slower than 10 s (a hang) or an out-of-memory (2 GB); the
#   input is kept in BUILD_DIR/findings/. New corpus units stay in BUILD_DIR/corpus/ for the next
#   run. `make fuzz-smoke` (CI, in `make test`) runs 60 s; `make fuzz` 30 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:?usage: scripts/fuzz.sh SECONDS [BUILD_DIR]}
B=${2:-build-fuzz}
TARGETS=(fuzz_terrain_yaml fuzz_config fuzz_mjcf)

if [ ! -f "$B/CMakeCache.txt" ]; then
  mkdir -p "$B"
  cmake -S . -B "$B" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1" -DQUADSTEP_FUZZ=ON > "$B/configure.log"
fi
cmake --build "$B" -j "$(nproc)" --target "${TARGETS[@]}"

# Seeds: every input file the repository has, with the target's selector byte in front
# (fuzz/fuzz_*.cc say what it selects).
seeds="$B/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{fuzz_terrain_yaml,fuzz_config,fuzz_mjcf} "$B/corpus" "$B/findings"
seed() {  # seed TARGET BYTE FILE: BYTE (octal) + FILE as one seed
  { printf "\\$2"; cat "$3"; } > "$seeds/$1/$(basename "$3").$2"
}
for f in terrains/*.yaml tests/data/terrains/*.yaml tests/data/bad_terrains/*; do
  [ -f "$f" ] && seed fuzz_terrain_yaml 000 "$f"
done
for f in terrains/families/*.yaml; do seed fuzz_terrain_yaml 001 "$f"; done
i=0
for f in config/*.yaml; do  # the sections in the target's (sorted) order
  seed fuzz_config "$(printf '%03o' $i)" "$f"
  i=$((i + 1))
done
# The corpus's --set assignments, a seed each (section byte 0, an empty file of that section
# would drop it, so the run section's own text goes first).
n=0
grep -o -- "--set [^ 	]*" tests/data/bad_inputs.tsv | sort -u | sed "s/^--set //; s/^'//; s/'\$//" |
  while IFS= read -r a; do
    n=$((n + 1))
    { printf '\\000'; cat "$(ls config/*.yaml | head -1)"; printf '\n--set\n%s\n' "$a"; } \
      > "$seeds/fuzz_config/set$n"
  done
for f in models/hyq/hyq.xml fuzz/corpus/mjcf/*.xml; do
  [ -f "$f" ] && { seed fuzz_mjcf 000 "$f"; seed fuzz_mjcf 001 "$f"; }
done

echo "fuzz: ${#TARGETS[@]} targets, ${SECONDS_PER_TARGET} s each, side by side"
pids=()
for t in "${TARGETS[@]}"; do
  mkdir -p "$B/corpus/$t"
  ( cd "$B" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "fuzz/$t" "corpus/$t" "seeds/$t" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 \
      -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="findings/$t-" -print_final_stats=1 \
      > "fuzz-$t.log" 2>&1 ) &
  pids+=($!)
done
status=0
for k in "${!TARGETS[@]}"; do
  t=${TARGETS[$k]}
  if wait "${pids[$k]}"; then
    echo "fuzz: $t: $(grep -o 'stat::number_of_executed_units: [0-9]*' "$B/fuzz-$t.log" | awk '{print $2}') inputs, no finding ($(ls "$B/corpus/$t" | wc -l) corpus units)"
  else
    echo "fuzz: $t FOUND A PROBLEM: $B/fuzz-$t.log, input in $B/findings/" >&2
    grep -E "ERROR|SUMMARY|fuzz:" "$B/fuzz-$t.log" | head -5 >&2
    status=1
  fi
done
exit $status
