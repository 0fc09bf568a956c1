#!/usr/bin/env bash
# The symbolic half of the curriculum paper's Tables 1 and 2 (docs/a3c.md, "Seed-scale
# curriculum experiment") on one pair of stores, as a sequence of `shoal sweep --only` steps:
# each expert arm's pre-training followed by the baseline (RPP's turn only) and the arm's
# fine-tuning, five seeds at a time, RPP first, then +SPR and +FM in turn. Every run is one
# thread (the sync schedule); each step runs on RANKS MPI ranks (default 2, one per core), which
# share the step's runs and write one store.
#   scripts/seed003_symbolic.sh main      # sweeps/seed003_table{1,2}.json, seeds 1-10
#   scripts/seed003_symbolic.sh rerun     # sweeps/seed003_table{1,2}_rerun.json, seeds 11-20
#   scripts/seed003_symbolic.sh main rpp  # only the baseline and RPP (spr: +SPR and +FM)
#   scripts/seed003_symbolic.sh all       # main rpp, rerun rpp, main spr, rerun spr
# Each step skips the runs already stored, so rerunning the script resumes it (after a kill, or
# on another machine from the committed records: an absent expert checkpoint is trained again
# from its record). A store is locked by the sweep writing it; a step that finds its store
# locked by another process waits and retries. SHOAL (default build/release/apps/shoal) is the
# binary. PRESET (default symbolic,sync) picks the observation setup: the pixel half of the same
# tables is `PRESET=conv,reference RANKS=1 scripts/seed003_symbolic.sh main rpp` and then
# `... main spr` (one rank: a reference-schedule run keeps both cores busy with its 16 workers).
# CHUNK (default 5) is how many seeds each step runs: CHUNK=1 finishes one seed's pre-training,
# baseline and fine-tuning before the next seed starts, which suits the pixel half, where one
# run takes half an hour and a session ends in the middle of the lane.
set -u
self="$(cd "$(dirname "$0")" && pwd)/$(basename "$0")"
cd "$(dirname "$0")/.."
shoal=${SHOAL:-build/release/apps/shoal}
ranks=${RANKS:-2}
preset=${PRESET:-symbolic,sync}
if [ "${1:-}" = all ]; then
  for phase in "main rpp" "rerun rpp" "main spr" "rerun spr"; do "$self" $phase; done
  exit
fi
phase=${2:-both}
chunk=${CHUNK:-5}
case "${1:-}" in
  main) suffix=; lo=1 ;;
  rerun) suffix=_rerun; lo=11 ;;
  *) echo "usage: $0 main|rerun [rpp|spr] | all" >&2; exit 2 ;;
esac
# The store's 10 seeds as ranges of `chunk` seeds: 1-5 6-10, or 1-1 2-2 ... with CHUNK=1.
chunks=
for ((a = lo; a < lo + 10; a += chunk)); do
  b=$((a + chunk - 1))
  [ $b -gt $((lo + 9)) ] && b=$((lo + 9))
  chunks="$chunks $a-$b"
done
t1=sweeps/seed003_table1$suffix.json
t2=sweeps/seed003_table2$suffix.json
launch=()
[ "$ranks" -gt 1 ] && launch=(mpirun -np "$ranks" --oversubscribe --allow-run-as-root)
step() {
  while :; do
    echo "== $(date -u +%FT%TZ) $*"
    out=$("${launch[@]}" "$shoal" sweep "$@" --only preset="$preset" --quiet 2>&1)
    code=$?
    echo "$out" | tail -3
    if [ $code -ne 0 ] && echo "$out" | grep -q "another sweep is writing this folder"; then
      sleep 60
      continue
    fi
    [ $code -eq 0 ] || echo "== step failed ($code): $*"
    return
  done
}
base() { step "$t2" --only 'expert={}' --only seed="$1"; }
pre() { step "$t1" --only variant="$1" --only seed="$2"; }
fine() { step "$t2" --only expert.arm="$1" --only seed="$2"; }
[ "$phase" != spr ] && for seeds in $chunks; do
  pre rpp "$seeds"
  base "$seeds"
  fine RPP "$seeds"
done
# +SPR and +FM take turns seed by seed, so a lane cut short leaves the two arms with as many
# seeds each (or one apart), not one arm complete and the other empty.
[ "$phase" != rpp ] && for seeds in $chunks; do
  for arm in spr:+SPR fm:+FM; do
    pre "${arm%%:*}" "$seeds"
    fine "${arm##*:}" "$seeds"
  done
done
echo "== $(date -u +%FT%TZ) lane $1 $phase done"
