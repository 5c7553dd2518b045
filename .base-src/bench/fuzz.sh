#!/usr/bin/env bash
# Runs the request-path fuzzer ($FUZZ_BUILD_DIR/fuzz_request, default build-fuzz; the test command
# builds it in build-asan) for SECONDS (default 600) on a copy of
# tests/fuzz/corpus and prints executions, crashes and sanitizer reports. CI runs it for 60 s;
# a release gets a >= 10 minute run: `bash bench/fuzz.sh 600`. Exit status 1 on any finding.
# New interesting inputs stay in <dir>/corpus; copy small ones into tests/fuzz/corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
dir=${FUZZ_BUILD_DIR:-build-fuzz}
bin=$dir/fuzz_request
[ -x "$bin" ] || { echo "build it first: see scripts/test.sh (build-asan)"; exit 2; }
mkdir -p "$dir/corpus" "$dir/artifacts"
log=$dir/fuzz.log
status=0
ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
  -artifact_prefix="$dir/artifacts/" -print_final_stats=1 \
  "$dir/corpus" tests/fuzz/corpus >"$log" 2>&1 || status=$?
execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
findings=$(ls "$dir/artifacts" | wc -l)
reports=$(grep -c -E "ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error:" "$log" || true)
echo "fuzz_request: ${seconds} s, ${execs:-0} executions, ${findings} crash/timeout artifacts, ${reports} sanitizer reports"
if [ "$status" -ne 0 ] || [ "$findings" -ne 0 ] || [ "$reports" -ne 0 ]; then
  tail -40 "$log"
  exit 1
fi
