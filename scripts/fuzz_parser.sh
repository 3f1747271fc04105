#!/usr/bin/env bash
# Fuzz the vendored pomdp-solve's .POMDP parser with libFuzzer for N seconds (default 300).
# Not part of CI: run by hand, e.g. `scripts/fuzz_parser.sh 300`. Needs clang
# (`apt-get install clang`). Seeds: tests/data/problems and tests/data/bad_pomdp, plus the
# original's problems and malformed inputs when a reference folder is found
# ($ATEPOMDP_REFERENCE, else ../shared/reference). Crashes land in $WORK (default
# build/fuzz-parser/).
set -euo pipefail
seconds="${1:-300}"
repo="$(cd "$(dirname "$0")/.." && pwd)"
solver="$repo/vendor/pomdp-solve"
reference="${ATEPOMDP_REFERENCE:-$repo/../shared/reference}"
work="${WORK:-$repo/build/fuzz-parser}"

command -v clang >/dev/null 2>&1 || { echo "clang is missing: apt-get install clang" >&2; exit 1; }
make -s -C "$solver" fuzz
mkdir -p "$work/corpus" "$work/crashes"
[ -d "$reference/problems" ] || echo "no reference folder at $reference: seeding from the project's own files only"
for f in "$repo"/tests/data/problems/*.POMDP "$repo"/tests/data/bad_pomdp/* \
         "$reference"/problems/*.POMDP "$reference"/malformed/*.POMDP; do
    [ -f "$f" ] && cp -n "$f" "$work/corpus/" 2>/dev/null || true
done
echo "fuzzing for ${seconds}s; corpus $work/corpus ($(ls "$work/corpus" | wc -l) files)"
"$solver/build/fuzz_parser" -max_total_time="$seconds" -dict="$solver/fuzz/pomdp.dict" \
    -rss_limit_mb=2048 -max_len=131072 -print_final_stats=1 \
    -artifact_prefix="$work/crashes/" "$work/corpus" 2>&1 | tee "$work/last-run.log" | tail -25
echo "log: $work/last-run.log; crashes (if any): $(ls "$work/crashes" | wc -l) in $work/crashes"
