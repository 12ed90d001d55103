#!/usr/bin/env bash
# Draws the figures of docs/reproduction.md and README.md into docs/figures/ (about five
# minutes on 2 cores). Rerun it whenever the model changes.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q --bin dbtd
dbtd=target/release/dbtd
out=docs/figures
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Fig. 7: DBTD and RGD at 40 r/min (speeds, spectra, depths of cut).
$dbtd simulate -q --duration 60 --plot "$out/fig07_dbtd_40rpm.png"
$dbtd simulate -q --duration 60 --model rgd --plot "$out/fig07_rgd_40rpm.png"
# Figs. 8-10, 12-15: runs at 50, 70, 120, 240, 270 r/min (depths, speeds, lateral motion).
for rpm in 50 70 120 240 270; do
  $dbtd simulate -q --duration 60 --rpm $rpm --plot "$out/fig_dbtd_${rpm}rpm.png"
done
# The literal equations: bounded backward whirl at 270 r/min; at 40 r/min the lateral
# motion runs away and the run stops (exit status 2), its figure up to then.
$dbtd simulate -q --duration 60 --rpm 270 --literal --plot "$out/fig15_literal_270rpm.png"
status=0
$dbtd simulate -q --duration 60 --rpm 40 --literal --plot "$out/literal_40rpm_runaway.png" 2>/dev/null || status=$?
[ "$status" -eq 2 ] || { echo "the literal run at 40 r/min should stop (status 2), got $status" >&2; exit 1; }
# Figs. 11 and 16: SSI, SSFI and LVII against rotary speed, DBTD beside RGD.
$dbtd sweep -q --rpm 30:150:10 --model dbtd,rgd --duration 60 --out "$tmp/speed.csv" --plot "$out/fig11_16_indices.png"
# A stick-slip map over rotary speed and weight on bit.
$dbtd sweep -q --rpm 30:130:20 --wob 30e3:70e3:20e3 --model dbtd,rgd --duration 40 --out "$tmp/map.csv" --plot "$out/map_rpm_wob.png"
echo "figures in $out"
