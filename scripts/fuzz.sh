#!/usr/bin/env bash
# A short fuzz run (docs/fuzzing.md): builds the fuzz preset (clang, libFuzzer, ASan + UBSan),
# replays every seed and kept reproducer (ctest), then fuzzes each target for SECONDS (default
# 15). New inputs go to a scratch corpus; a crash leaves its input in build/fuzz/artifacts/ and
# makes the script fail.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-15}"
targets=(fuzz_maze_map fuzz_kong_map fuzz_idx fuzz_config fuzz_checkpoint)

cmake --preset fuzz > /dev/null
cmake --build --preset fuzz -j "${JOBS:-$(nproc)}"
ctest --preset fuzz

artifacts=build/fuzz/artifacts
scratch=$(mktemp -d)
trap 'rm -rf "${scratch}"' EXIT
mkdir -p "${artifacts}"
for t in "${targets[@]}"; do
  echo "=== ${t} (${seconds} s) ==="
  dirs=("${scratch}/${t}" "tests/fuzz/corpus/${t}")
  if [ -d "tests/fuzz/regressions/${t}" ]; then dirs+=("tests/fuzz/regressions/${t}"); fi
  mkdir -p "${scratch}/${t}"
  # Limits: any input that allocates over 256 MB at once, uses 2 GB or runs 10 s is a finding.
  if ! "build/fuzz/tests/fuzz/${t}" -max_total_time="${seconds}" -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb=256 -print_final_stats=1 -artifact_prefix="${artifacts}/${t}-" \
    "${dirs[@]}" > "${scratch}/${t}.log" 2>&1; then
    tail -n 60 "${scratch}/${t}.log"
    echo "fuzz.sh: ${t} found a problem; the input is in ${artifacts}/"
    exit 1
  fi
  grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::peak_rss_mb)' "${scratch}/${t}.log" || true
done
echo "fuzz.sh: no findings"
