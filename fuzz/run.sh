#!/usr/bin/env bash
# Run each libFuzzer target for SECONDS (-max_total_time), FUZZ_JOBS at a time, on the seeds
# in fuzz/corpus/<target>/ plus the corpus grown so far in $FUZZ_OUT/corpus/<target>/ (new
# inputs are written there). Prints one line per target (executions, coverage, corpus files
# before -> after) and, for a crash, the tail of its log and the saved input. Exit 1 if any
# target crashed, leaked, timed out or ran out of memory.
# usage: FUZZ_OUT=build/fuzz fuzz/run.sh SECONDS TARGET...
set -uo pipefail
cd "$(dirname "$0")/.."
secs=${1:?usage: run.sh SECONDS TARGET...}
shift
out=${FUZZ_OUT:-build/fuzz}

# Per target: a dictionary if there is one; the replay reader logs malformed lines on
# stderr, so the candump target runs with the target's stderr closed (libFuzzer and the
# sanitizers keep their own copy, fuzz_util.hpp's FUZZ_CHECK too).
extra_args() {
  local t=$1 a=()
  [ -f "fuzz/dict/$t.dict" ] && a+=("-dict=fuzz/dict/$t.dict")
  [ "$t" = candump ] && a+=("-close_fd_mask=2")
  echo "${a[@]}"
}

count() { find "$1" -maxdepth 1 -type f | wc -l; }

# Third-party leaks with a reproducer in fuzz/findings/ are suppressed (fuzz/lsan.supp).
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"

# run_one TARGET: fuzz it; its report goes to $out/logs/TARGET.report, its status is the exit.
run_one() {
  local t=$1 bin=$out/bin/fuzz_$1 corpus=$out/corpus/$1 art=$out/artifacts/$1 log=$out/logs/$1.log
  local rep=$out/logs/$1.report seeds before after rc execs speed inited last
  mkdir -p "$corpus" "$art" "$out/logs"
  seeds=$(count "fuzz/corpus/$t")
  before=$(count "$corpus")
  # shellcheck disable=SC2046
  "$bin" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
         -artifact_prefix="$art/" $(extra_args "$t") "$corpus" "fuzz/corpus/$t" > "$log" 2>&1
  rc=$?
  after=$(count "$corpus")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  inited=$(grep -m1 -E '^#[0-9]+[[:space:]]+INITED' "$log" | sed -E 's/.*cov: ([0-9]+) ft: ([0-9]+) corp: ([0-9]+).*/cov \1 ft \2 corp \3/')
  last=$(grep -E '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse|DONE|INITED)' "$log" | tail -1 | sed -E 's/.*cov: ([0-9]+) ft: ([0-9]+) corp: ([0-9]+).*/cov \1 ft \2 corp \3/')
  {
    if [ "$rc" = 0 ]; then
      echo "fuzz $t: ok, ${execs:-?} runs (${speed:-?}/s), $seeds seeds, start [$inited] end [$last], corpus dir $before -> $after files"
    else
      echo "fuzz $t: FAILED (exit $rc) after ${execs:-?} runs; log $log"
      # FUZZ_CHECK's message or the sanitizer's report (its stack), without the shadow-byte
      # legend; then the tail.
      sed -n -E '/^fuzz invariant failed|^==[0-9]+== ?ERROR/,/^SUMMARY/p' "$log" | grep -v -E '^Shadow|^  [A-Z][a-z ]+:|^(  |=>)0x' | head -80 | sed 's/^/    /'
      grep -v -E '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse)' "$log" | tail -12 | sed 's/^/    /'
      ls -l "$art" | sed 's/^/    /'
      # The inputs themselves, so a crash seen only on a CI clone can be replayed:
      #   base64 -d > crash.in; build/fuzz/bin/fuzz_$t crash.in
      for f in "$art"/*; do
        [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 8192 ] || continue
        echo "    base64 of $(basename "$f"):"
        base64 -w 100 "$f" | sed 's/^/      /'
      done
    fi
  } > "$rep"
  return "$rc"
}

# FUZZ_JOBS targets at a time (default: the CPU count): each still gets SECONDS of its own.
jobs=${FUZZ_JOBS:-$(nproc)}
echo "==> fuzz: $* for ${secs}s each, $jobs at a time, corpus under $out/corpus/"
declare -A pid_of
failed=()
for t in "$@"; do
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
  run_one "$t" &
  pid_of[$t]=$!
done
for t in "$@"; do
  wait "${pid_of[$t]}" || failed+=("$t")
  cat "$out/logs/$t.report"
done
if ((${#failed[@]})); then
  echo "fuzz: crashes in ${failed[*]} (inputs under $out/artifacts/)"
  exit 1
fi
echo "fuzz: $# targets, ${secs}s each, no crash"
