#!/usr/bin/env bash
# The command line refuses bad input with exit code 2 and a message naming the key and value,
# and writes no result file.
set -u
exe="$1"; tmp="$2"
rm -rf "$tmp"; mkdir -p "$tmp"
fail=0
expect() {  # expect CODE PATTERN -- ARGS...
  local code="$1" pattern="$2"; shift 3
  local out rc
  out=$("$exe" "$@" --out "$tmp/out" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ]; then echo "FAIL: '$*' exited $rc, expected $code: $out"; fail=1; fi
  if ! grep -q -- "$pattern" <<<"$out"; then echo "FAIL: '$*' output lacks '$pattern': $out"; fail=1; fi
}
expect 2 "cell.radius_um = -5" -- run apple --set cell.radius_um=-5
expect 2 "did you mean 'cell.turgor_kpa'" -- run apple --set cell.turgor_kp=100
expect 2 "limit pressure" -- run apple --set cell.turgor_kpa=5000 --set cell.osmotic_potential_kpa=-5000
expect 2 "moisture" -- run apple --moisture 1.5
expect 2 "neither a preset" -- run banana
expect 2 "numerics.time_step_s" -- run apple --set numerics.time_step_s=1e-7
if [ -e "$tmp/out/summary.json" ]; then echo "FAIL: a refused run wrote summary.json"; fail=1; fi
"$exe" schema | grep -q "cell.radius_um" || { echo "FAIL: schema lacks cell.radius_um"; fail=1; }
"$exe" check apple --resolution coarse >/dev/null 2>&1 || { echo "FAIL: check apple"; fail=1; }
[ $fail -eq 0 ] && echo "cli_errors: all refusals as expected"
exit $fail
