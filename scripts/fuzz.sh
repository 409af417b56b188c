#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan, the whole library instrumented) in
# their own build directory and runs each for a bounded time, then prints target, runs, crashes.
#
#   scripts/fuzz.sh            build, run every target FUZZ_SECONDS (default 60) s
#   scripts/fuzz.sh --seeds    build, then rewrite the seed corpus fuzz/corpus/<reader>/
#
# Environment: FUZZ_SECONDS, FUZZ_TARGETS (space-separated subset, e.g. "pcd ply"), FUZZ_BUILD_DIR
# (default build-fuzz), JOBS (build parallelism, default 2). Seeds come from fuzz/corpus/<reader>/
# and tests/data/fuzz_regressions/<reader>/; new inputs go to $FUZZ_BUILD_DIR/corpus/<reader>/ and
# findings (crash-*, timeout-*, oom-*, leak-*) to $FUZZ_BUILD_DIR/findings/<reader>/. Exits 1 when
# any target found something.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FUZZ_BUILD_DIR:-$root/build-fuzz}
seconds=${FUZZ_SECONDS:-60}
jobs=${JOBS:-2}
sanitizers="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"

for tool in clang clang++; do
  command -v "$tool" >/dev/null || { echo "fuzz.sh: $tool not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }
done

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ "-DCMAKE_C_FLAGS=$sanitizers" "-DCMAKE_CXX_FLAGS=$sanitizers" \
  -DARBOR_FUZZ=ON -DARBOR_BUILD_TESTS=OFF -DARBOR_BUILD_BENCH=OFF -DARBOR_WERROR=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target fuzz_all

if [[ "${1:-}" == "--seeds" ]]; then
  rm -rf "$root/fuzz/corpus"
  ASAN_OPTIONS=detect_leaks=0 "$build/fuzz/fuzz_make_seeds" "$root/fuzz/corpus" "$root/config"
  echo "seed corpus written to $root/fuzz/corpus"
  exit 0
fi

read -r -a targets <<<"${FUZZ_TARGETS:-$(tr '\n' ' ' <"$build/fuzz/fuzz_targets.txt")}"
rows=()
found=0
for target in "${targets[@]}"; do
  exe="$build/fuzz/fuzz_$target"
  [[ -x "$exe" ]] || { echo "fuzz.sh: no fuzzer $exe" >&2; exit 2; }
  work="$build/corpus/$target"
  findings="$build/findings/$target"
  mkdir -p "$work" "$findings"
  seeds=()
  for dir in "$root/fuzz/corpus/$target" "$root/tests/data/fuzz_regressions/$target"; do
    [[ -d "$dir" ]] && seeds+=("$dir")
  done
  log="$build/findings/$target.log"
  echo "fuzzing $target for ${seconds}s (log: $log)"
  rc=0
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$work" "${seeds[@]}" >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  crashes=$(find "$findings" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' \
    -o -name 'leak-*' -o -name 'slow-unit-*' \) | wc -l)
  if [[ $rc -ne 0 && $crashes -eq 0 ]]; then
    crashes="? (exit $rc)"  # died without leaving an input: read the log
  fi
  [[ "$crashes" != "0" ]] && found=1
  rows+=("$(printf '%-18s %12s %10s' "$target" "${runs:-?}" "$crashes")")
done

printf '\n%-18s %12s %10s\n' target runs crashes
printf '%s\n' "${rows[@]}"
if [[ $found -ne 0 ]]; then
  echo "findings under $build/findings/ (reproduce: $build/fuzz/fuzz_<target> <file>)"
  exit 1
fi
