#!/usr/bin/env bash
# Whole-process speed and memory of `dbtd simulate`, for one or more builds side by side.
#
#   bash benches/whole_process.sh BIN [BIN...]      (e.g. a build of main and this one)
#
# Per case, `dbtd simulate --duration 100 --summary` with default parameters and dt: the
# median wall time of REPS runs (default 3; the builds alternate so that they share the
# machine's load alike), shown as times real time beside the target. Then the peak RSS of
# 100 s and 1000 s at 120 r/min without --out. Prints figures; asserts nothing. A build is
# named by the directory above its `target/`.
set -euo pipefail
reps=${REPS:-3}
dur=${DURATION:-100}
bins=("$@")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

median() { sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
name() { basename "$(dirname "$(dirname "$(dirname "$1")")")"; }
wall() { { /usr/bin/time -f '%e' "$@" >/dev/null; } 2>&1 | tail -1; }
rss() { { /usr/bin/time -f '%M' "$@" >/dev/null; } 2>&1 | tail -1; }

printf '%-14s %-5s %6s %10s %12s %7s\n' build model r/min 'wall [s]' 'x real time' target
for c in "dbtd 40" "dbtd 120" "dbtd 270" "rgd 40" "rgd 120"; do
  read -r model rpm <<<"$c"
  target=1000
  [ "$model" = rgd ] && target=5000
  declare -A walls=()
  for _ in $(seq "$reps"); do
    for b in "${bins[@]}"; do
      walls[$b]+="$(wall "$b" simulate --model "$model" --rpm "$rpm" --duration "$dur" -q \
        --summary "$tmp/s.json") "
    done
  done
  for b in "${bins[@]}"; do
    w=$(tr ' ' '\n' <<<"${walls[$b]}" | grep . | median)
    printf '%-14s %-5s %6s %10.2f %12.0f %7s\n' "$(name "$b")" "$model" "$rpm" "$w" \
      "$(bc -l <<<"$dur / $w")" "$target"
  done
  unset walls
done

echo
printf '%-14s %15s %16s %7s\n' build 'RSS 100 s [KB]' 'RSS 1000 s [KB]' ratio
for b in "${bins[@]}"; do
  a=$(rss "$b" simulate --rpm 120 --duration 100 -q)
  z=$(rss "$b" simulate --rpm 120 --duration 1000 -q)
  printf '%-14s %15s %16s %7.2f\n' "$(name "$b")" "$a" "$z" "$(bc -l <<<"$z / $a")"
done
