#!/usr/bin/env bash
# The symbolic half of the curriculum paper's Tables 1 and 2 (docs/a3c.md, "Seed-scale
# curriculum experiment"), as two lanes of `shoal sweep --only` steps that together fill the 2
# cores: every run is one thread (the sync schedule), and each lane runs its steps in order, so
# an expert's fine-tuning starts after its pre-training. Every step skips the runs already
# stored, so rerunning a lane resumes it (after a kill, or on another machine from the committed
# records: an absent expert checkpoint is trained again from its record).
#   scripts/seed003_symbolic.sh A &   scripts/seed003_symbolic.sh B &
# SHOAL (default build/release/apps/shoal) is the binary; WAIT_PID, if set, is a process to wait
# for first (a sweep of the same lane already running).
set -u
cd "$(dirname "$0")/.."
shoal=${SHOAL:-build/release/apps/shoal}
t1=sweeps/seed003_table1.json
t2=sweeps/seed003_table2.json
sym=(--only preset=symbolic,sync)
if [ -n "${WAIT_PID:-}" ]; then
  while kill -0 "$WAIT_PID" 2>/dev/null; do sleep 10; done
fi
step() {
  echo "== $(date -u +%FT%TZ) $*"
  "$shoal" sweep "$@" "${sym[@]}" --quiet || echo "== step failed: $*"
}
pre() { step "$t1" --only variant="$1" --only seed="$2"; }
fine() { step "$t2" --only expert.arm="$1" --only seed="$2"; }
case "${1:-}" in
  A)
    pre rpp 1-5; fine RPP 1-5; pre rpp 6-10; fine RPP 6-10
    pre fm 1-5; fine +FM 1-5; pre fm 6-10; fine +FM 6-10 ;;
  B)
    step "$t2" --only 'expert={}' --only seed=1-5; step "$t2" --only 'expert={}' --only seed=6-10
    pre spr 1-5; fine +SPR 1-5; pre spr 6-10; fine +SPR 6-10 ;;
  *) echo "usage: $0 A|B" >&2; exit 2 ;;
esac
echo "== $(date -u +%FT%TZ) lane ${1} done"
