#!/bin/bash
# World-model training speed of two builds, alternated in one run (docs/world_model.md, "Encoder
# and training speed"): 20-s `worldmodel train` runs on 2 threads at batch 32 and 16, old then new,
# twice, then `worldmodel bench` of each (GEMM and FMA peaks, encoder forward+backward). Prints
# subsequences/s per run, the encoder's images per subsequence, and the bench tables.
#
#   SHOAL_MNIST_DIR=data/mnist scripts/worldmodel_speed.sh OLD_SHOAL NEW_SHOAL [OUT_DIR]
#
# PAUSE="pid ..." stops those processes (SIGSTOP) for the measurement and continues them after,
# e.g. the ranks of a sweep, so that the figures are from a quiet machine.
set -euo pipefail
old=${1:?usage: worldmodel_speed.sh OLD_SHOAL NEW_SHOAL [OUT_DIR]}
new=${2:?usage: worldmodel_speed.sh OLD_SHOAL NEW_SHOAL [OUT_DIR]}
out=${3:-$(mktemp -d)}
mkdir -p "$out"
pause=${PAUSE:-}
if [ -n "$pause" ]; then
  # shellcheck disable=SC2086  # a list of pids, split on purpose
  kill -STOP $pause
  # shellcheck disable=SC2064,SC2086  # the list as it is now
  trap "kill -CONT $pause" EXIT
  sleep 3
fi
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
rate() {  # subsequences/s and images per subsequence of a run's log
  python3 - "$1" <<'EOF'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
done = [l for l in lines if l["event"] == "done"][0]
train = [l for l in lines if l["event"] == "train"]
ips = train[-1].get("images_per_subsequence", "-") if train else "-"
print(f"{done['samples'] / done['seconds']:.0f} subsequences/s, images/subsequence {ips}")
EOF
}
for rep in 1 2; do
  for batch in 32 16; do
    for which in old new; do
      bin=$old
      [ "$which" = new ] && bin=$new
      dir="$out/${which}_b${batch}_r${rep}"
      "$bin" worldmodel train --time-budget 20 --threads 2 --batch "$batch" --lr 1e-3 \
        --out "$dir" > /dev/null 2>&1
      echo "$which batch $batch round $rep: $(rate "$dir/train.jsonl")"
    done
  done
done
for which in old new; do
  bin=$old
  [ "$which" = new ] && bin=$new
  echo "$which: worldmodel bench --threads 1 2 --seconds 0.5"
  "$bin" worldmodel bench --threads 1 2 --seconds 0.5
done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
