#!/usr/bin/env bash
# Rerun the measurements of docs/performance.md and print what each command says.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --examples --quiet
run() { echo "== $*"; "$@"; echo; }
run cargo run --release --quiet -- plan --no-db --threads 2 --quiet
run cargo run --release --quiet --example paper_pso
run cargo run --release --quiet --example smpso_zdt1
run cargo run --release --quiet --example foundation_speed
run cargo run --release --quiet --example mngf_timing
run cargo run --release --quiet --example db_scale -- 200000
