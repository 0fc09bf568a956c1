#!/usr/bin/env bash
# The whole test suite: installs what is missing, then builds and runs ctest under the release
# preset and under AddressSanitizer + UBSan (the asan preset), then the perf gate
# (docs/perf_gate.md) and a short fuzz run (docs/fuzzing.md).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install_deps.sh
jobs=$(nproc)
for preset in release asan; do
  echo "=== ${preset} ==="
  cmake --preset "${preset}" > /dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  SHOAL="build/${preset}/apps/shoal" scripts/fetch_mnist.sh || echo "MNIST fetch failed: the real-data test will skip"
  ctest --preset "${preset}" -j "${jobs}"
done

echo "=== perf gate ==="
scripts/perf_gate.sh
ctest --preset gate
echo "=== fuzz ==="
scripts/fuzz.sh 10
