#!/usr/bin/env bash
# The symbolic half of the curriculum paper's Tables 1 and 2 (docs/a3c.md, "Seed-scale
# curriculum experiment"), as two lanes of `shoal sweep --only` steps that together fill the 2
# cores: every run is one thread (the sync schedule), and each lane runs its steps in order, so
# an expert's fine-tuning starts after its pre-training. Every step skips the runs already
# stored, so rerunning a lane resumes it (after a kill, or on another machine from the committed
# records: an absent expert checkpoint is trained again from its record).
#   scripts/seed003_symbolic.sh A &   scripts/seed003_symbolic.sh B &
# SHOAL (default build/release/apps/shoal) is the binary; WAIT_PID, if set, is a process to wait
# for first (a sweep of the same lane already running); RERUN=1 runs the independent rerun
# (sweeps/seed003_table{1,2}_rerun.json: seeds 11-20, a second store) instead.
set -u
cd "$(dirname "$0")/.."
shoal=${SHOAL:-build/release/apps/shoal}
suffix=${RERUN:+_rerun}
t1=sweeps/seed003_table1$suffix.json
t2=sweeps/seed003_table2$suffix.json
first=1-5; second=6-10
[ -n "${RERUN:-}" ] && first=11-15 && second=16-20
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
    pre rpp $first; fine RPP $first; pre rpp $second; fine RPP $second
    pre fm $first; fine +FM $first; pre fm $second; fine +FM $second ;;
  B)
    step "$t2" --only 'expert={}' --only seed=$first; step "$t2" --only 'expert={}' --only seed=$second
    pre spr $first; fine +SPR $first; pre spr $second; fine +SPR $second ;;
  *) echo "usage: $0 A|B" >&2; exit 2 ;;
esac
echo "== $(date -u +%FT%TZ) lane ${1} done"
