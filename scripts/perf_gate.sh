#!/usr/bin/env bash
# The CI perf-regression gate (docs/perf_gate.md): builds the gate preset's fixed-work drivers
# and Python module (AVX2, which valgrind decodes), counts each case's instructions under
# callgrind and compares them with bench/baseline/perf_gate.json. Arguments go to scripts/perf_gate.py, e.g.
#   scripts/perf_gate.sh                    # the gate (exit 1 on a regression)
#   scripts/perf_gate.sh --update-baseline  # rewrite the baseline after an intended change
# The informational timing part uses the release build's shoal_micro_bench when it exists.
set -euo pipefail
cd "$(dirname "$0")/.."

cmake --preset gate > /dev/null
cmake --build --preset gate -j "${JOBS:-$(nproc)}"
bench=()
if [ -x build/release/bench/shoal_micro_bench ]; then
  bench=(--bench build/release/bench/shoal_micro_bench)
fi
exec python3 scripts/perf_gate.py --driver build/gate/bench/gate_step_count \
  --learner-driver build/gate/bench/gate_learner_count --python-dir build/gate/python \
  --baseline bench/baseline/perf_gate.json "${bench[@]}" "$@"
