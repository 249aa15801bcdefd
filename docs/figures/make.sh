#!/usr/bin/env bash
# Makes the README's figures from the README's own example run:
#   bash docs/figures/make.sh      (from the project root; about 10 s)
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -q
gs=target/release/graspswarm
db="${TMPDIR:-/tmp}/graspswarm-readme-$$.db"
rm -f "$db"*
for seed in 1 2 3; do $gs plan --quiet --db "$db" --seed "$seed" >/dev/null; done
$gs plan --quiet --db "$db" --object barrel --seed 1 >/dev/null
out=docs/figures
$gs plot front --db "$db" --object sphere -o $out/front.png
$gs plot convergence --db "$db" --object sphere -o $out/convergence.png
$gs plot grasp --db "$db" --grasp 1 --width 1500 --height 650 -o $out/grasp.png
$gs plot snapshots --db "$db" --run 1 --width 1600 --height 600 -o $out/snapshots.png
$gs plot metrics --db "$db" --where 'feasible = 1' -o $out/metrics.png
rm -f "$db"*
