#!/usr/bin/env bash
# The study's figures: the paper's Figures 3-5 (best grasp at iterations 5, 20, 35, 50 of the
# paper's PSO on the sphere, cube and barrel) and the fronts and convergence of the MOPSO
# extension. From the project root: `bash papers/walha2012/figures.sh` (about a minute).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -q
gs=target/release/graspswarm
out=papers/walha2012/figures
mkdir -p "$out"
db="${TMPDIR:-/tmp}/graspswarm-walha2012-$$.db"
rm -f "$db"*
run=0
# The paper's planner as it states it (--feasibility paper), seed 1.
for object in sphere cube barrel; do
  seed=1
  $gs plan --quiet --db "$db" --object $object --algorithm pso --objectives stability \
    --contact-mode paper --feasibility paper --approach 0,0,-1 --particles 100 --iterations 50 \
    --seed $seed >/dev/null
  run=$((run + 1))
  $gs plot snapshots --db "$db" --run $run --iterations 5,20,35,50 --width 1600 --height 600 \
    --title "paper's PSO (stability, paper contacts and rule): $object, seed $seed" -o "$out/snapshots_$object.png"
done
for object in sphere cube barrel; do
  for seed in 1 2 3 4 5; do
    $gs plan --quiet --db "$db" --object $object --seed $seed >/dev/null
  done
  $gs plot front --db "$db" --object $object --algorithm smpso --title "smpso (stability, mngf), close mode: $object, 5 seeds" \
    -o "$out/front_$object.png"
  $gs plot convergence --db "$db" --object $object --algorithm smpso --title "smpso on $object: 5 seeds" \
    -o "$out/convergence_$object.png"
done
# The first non-dominated cube grasp of the first smpso run on the cube.
cube_run=$($gs db runs "$db" --format csv | awk -F, '$6 == "cube" && $7 == "smpso" {print $1; exit}')
$gs plot grasp --db "$db" --grasp "$($gs db grasps "$db" --run "$cube_run" --pareto --limit 1 --format csv | tail -1 | cut -d, -f1)" \
  --width 1500 --height 650 -o "$out/grasp_cube.png"
rm -f "$db"*
