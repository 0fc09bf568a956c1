#!/usr/bin/env bash
# Interleaved schedule comparison: reference and fast, same seed back to back, so load hits both.
set -u
cd /work/main
out=${OUT:-docs/results/a3c_schedules/runs}
steps=${STEPS:-200000}
mkdir -p "$out"
for seed in ${SEEDS:-1 2 3 4 5}; do
  for preset in ${PRESETS:-reference fast}; do
    f="$out/${preset}_seed$seed"
    [ -s "$f.txt" ] && continue
    uptime > "$f.load"
    build/release/apps/shoal a3c train --preset symbolic,$preset --quiet --steps $steps \
      --log "$f.jsonl.tmp" --eval 200 \
      --config "{\"seed\": $seed, \"log_interval_s\": 1, \"env\": {\"maps\": [\"monster_kong/ladder_1a.csv\"], \"rpp\": true}}" \
      > "$f.txt.tmp" 2>&1 && mv "$f.jsonl.tmp" "$f.jsonl" && mv "$f.txt.tmp" "$f.txt"
    uptime >> "$f.load"
  done
done
