#!/usr/bin/env bash
# Runs fuzz targets of build-fuzz one after the other, SECONDS each, on one core (-jobs=1), from
# their seeds (build-fuzz/seeds/TARGET) and the corpus they grew before (build-fuzz/corpus/TARGET);
# a crasher is written to build-fuzz/crashes/TARGET/. Prints one Markdown row per target and exits 1
# when any target found something.
#   fuzz/run.sh SECONDS [TARGET ...]     (default: every target; `make fuzz FUZZ_SECONDS=600` calls it)
set -uo pipefail
SECONDS_EACH=${1:-60}
shift || true
B=${FUZZ_BUILD:-build-fuzz}
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(checkpoint_fuzz config_fuzz settings_fuzz sources_fuzz image_fuzz control_fuzz stanford_fuzz web_fuzz voice_fuzz)
mkdir -p "$B/logs"
echo "| target | executions | seconds | rate | crashes, leaks, UB, timeouts, OOM | edges | features | corpus |"
echo "|---|---|---|---|---|---|---|---|"
status=0
for t in "${TARGETS[@]}"; do
  seeds=$B/seeds/$t
  [ "$t" = checkpoint_fuzz ] && seeds=$B/seeds/checkpoint
  mkdir -p "$B/corpus/$t" "$B/crashes/$t" "$seeds"
  log=$B/logs/$t.log
  # the checkpoint reader's own allocations of 2^62 floats are refused by the allocator, not leaks:
  # it keeps detect_leaks=0 as before; every other target runs with leak detection on
  leaks=1
  [ "$t" = checkpoint_fuzz ] && leaks=0
  # voice_fuzz: the one leak of Debian's pocketsphinx itself is suppressed by name (fuzz/lsan_voice.supp)
  extra_asan= lsan=
  [ "$t" = voice_fuzz ] && extra_asan=:fast_unwind_on_malloc=0 && lsan=suppressions=$(dirname "$0")/lsan_voice.supp
  start=$(date +%s)
  ASAN_OPTIONS=detect_leaks=$leaks:allocator_may_return_null=1$extra_asan LSAN_OPTIONS=$lsan UBSAN_OPTIONS=print_stacktrace=1 \
    "$B/$t" -max_total_time="$SECONDS_EACH" -timeout=25 -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$B/crashes/$t/" "$B/corpus/$t" "$seeds" > "$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  execs=$(awk '/stat::number_of_executed_units:/ {print $2}' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  corp=$(ls "$B/corpus/$t" | wc -l)
  found=$(ls "$B/crashes/$t" | wc -l)
  [ "$rc" -eq 0 ] || status=1
  rate=$(( ${execs:-0} / (secs > 0 ? secs : 1) ))
  echo "| $t | ${execs:-?} | $secs | $rate/s | $([ "$rc" -eq 0 ] && echo 0 || echo "FOUND (exit $rc, $found file(s) in $B/crashes/$t; $log)") | ${cov:-?} | ${ft:-?} | $corp |"
done
exit $status
