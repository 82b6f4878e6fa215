#!/usr/bin/env bash
# A series killed (SIGKILL) in the middle of a state and started again with the same output folder
# skips the finished state, resumes the interrupted one from its checkpoint, and writes the same
# results as an uninterrupted series (every column but the wall times).
set -euo pipefail
celldry="$1"
work="$2"
rm -rf "$work" && mkdir -p "$work"

# kill_when FILE LOG RESULT ARGS...: runs celldry ARGS (output to LOG) in the background, kills it
# (SIGKILL) as soon as the checkpoint FILE appears, and checks that it was killed in the middle:
# FILE written, RESULT (the finished run's table) not
kill_when() {
  local file="$1" log="$2" result="$3"
  shift 3
  "$celldry" "$@" > "$log" 2>&1 &
  local pid=$!
  for _ in $(seq 1 1200); do
    [ -f "$file" ] && break
    sleep 0.1
  done
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  test -f "$file" || { echo "no checkpoint $file was written before the kill"; exit 1; }
  test ! -f "$result" || { echo "the run finished ($result) before it was killed"; exit 1; }
}

# the dynamic method: its states are long enough to be killed in the middle (the relaxation
# method restarts bit for bit too: test_restart)
args=(series apple --resolution coarse --states 1,0.5 --checkpoint-every 2000 --set steady.method=dynamic)
"$celldry" "${args[@]}" --out "$work/whole" > "$work/whole.log" 2>&1

kill_when "$work/killed/state_0.5/checkpoint.ckpt" "$work/first.log" "$work/killed/series.csv" "${args[@]}" --out "$work/killed"

"$celldry" "${args[@]}" --out "$work/killed" > "$work/second.log" 2>&1
grep -q "fresh state: finished earlier" "$work/second.log" || { echo "the finished fresh state was run again"; cat "$work/second.log"; exit 1; }
grep -q "state X/X0=0.5: resuming from step" "$work/second.log" || { echo "the interrupted state did not resume"; exit 1; }
test ! -f "$work/killed/state_0.5/checkpoint.ckpt" || { echo "the running checkpoint was not removed"; exit 1; }

# identical results, wall times aside
strip() { grep -v '^#' "$1" | python3 -c '
import csv, sys
rows = list(csv.DictReader(sys.stdin))
for r in rows:
    r.pop("wall_time_s")
    print(",".join(f"{k}={v}" for k, v in r.items()))'; }
diff <(strip "$work/whole/series.csv") <(strip "$work/killed/series.csv")

# a changed configuration in the same folder is refused, naming the key (exit 2)
set +e
"$celldry" "${args[@]}" --set fluid.viscosity_pa_s=0.2 --out "$work/killed" > "$work/third.log" 2>&1
rc=$?
set -e
test "$rc" -eq 2 || { echo "expected exit 2 for another configuration, got $rc"; exit 1; }
grep -q "fluid.viscosity_pa_s" "$work/third.log"
# a tissue whose middle lamella forms at the fresh steady state (tissue.lamella_formed =
# fresh_state): killed in its dried state, it forms the same bonds again from the fresh state's
# checkpoint and resumes to the same tissue.csv and final particles
targs=(tissue apple --cells 2,1,1 --geometry voronoi --resolution coarse --states 1,0.7 --checkpoint-every 500
       --set tissue.lamella_formed=fresh_state --threads 1)
"$celldry" "${targs[@]}" --out "$work/tissue-whole" > "$work/tissue-whole.log" 2>&1
kill_when "$work/tissue-killed/state_0.7/checkpoint.ckpt" "$work/tissue-first.log" "$work/tissue-killed/tissue.csv" \
  "${targs[@]}" --out "$work/tissue-killed"
"$celldry" "${targs[@]}" --out "$work/tissue-killed" > "$work/tissue-second.log" 2>&1
grep -q "middle-lamella bonds formed at the steady state" "$work/tissue-second.log" ||
  { echo "the resumed tissue did not form its bonds"; cat "$work/tissue-second.log"; exit 1; }
grep -q "state X/X0=0.7: resuming from step" "$work/tissue-second.log" || { echo "the tissue's dried state did not resume"; exit 1; }
diff <(strip "$work/tissue-whole/tissue.csv") <(strip "$work/tissue-killed/tissue.csv")
cmp "$work/tissue-whole/state_0.7/final.xyz" "$work/tissue-killed/state_0.7/final.xyz"
echo "resume test passed"
