#!/usr/bin/env python3
"""Rerun the timed commands of docs/performance.md and rewrite its measured tables.

`python3 docs/performance.py` (from anywhere): builds the release examples, runs each command
once, reads the figures it prints, and replaces the part of docs/performance.md between the
`measured: begin` and `measured: end` markers with the tables, the date and the machine.
Everything else in the file (comparisons with other tools, the database's scale figures) is
kept as it is. Standard library only.
"""

import datetime
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(ROOT, "docs", "performance.md")


def run(args):
    """Run a command in the project, return its standard output (stderr shown on failure)."""
    out = subprocess.run(args, cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"error: {' '.join(args)}: exit {out.returncode}: {out.stderr.strip()}")
    return out.stdout


def number(pattern, text, what):
    m = re.search(pattern, text, re.M)
    if not m:
        sys.exit(f"error: no {what} in the output:\n{text}")
    return m.group(1)


def machine():
    model = "unknown processor"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count()} cores, {model}"


def main():
    run(["cargo", "build", "--release", "--quiet", "--examples", "--bins"])
    exe = lambda name: os.path.join(ROOT, "target", "release", name)
    examples = lambda name: os.path.join(ROOT, "target", "release", "examples", name)

    t = time.perf_counter()
    plan = run([exe("graspswarm"), "plan", "--no-db", "--threads", "2", "--quiet"])
    wall = time.perf_counter() - t
    swarm = number(r"feasible\), ([0-9.]+) s", plan, "plan time")
    feasible = number(r"\((\d+) feasible\)", plan, "feasible count")
    paper = number(r"median ([0-9.]+) ms per run", run([examples("paper_pso")]), "paper PSO median")
    zdt = run([examples("smpso_zdt1")])
    zdt_ms = number(r"median ([0-9.]+) ms", zdt, "SMPSO median")
    zdt_hv = number(r"median HV ([0-9.]+)", zdt, "SMPSO hypervolume")
    fs = run([examples("foundation_speed")])
    fk = number(r"^FK, human hand.*?([0-9.]+) us", fs, "FK time")
    tips = number(r"^fingertip contacts, 5 fingers vs sphere\s+([0-9.]+) us", fs, "contacts")
    tips_mesh = number(r"^fingertip contacts, 5 fingers vs 2,000-tri mesh\s+([0-9.]+) us", fs, "mesh contacts")
    close = number(r"^close 5 fingers onto the sphere.*?([0-9.]+) us", fs, "closing")
    close_mesh = number(r"^close 5 fingers onto the 2,000-tri mesh\s+([0-9.]+) us", fs, "mesh closing")
    mt = run([examples("mngf_timing")])
    row = re.search(r"^sphere5\s+\S+\s+([0-9.]+)\s+\S+\s+\S+\s+([0-9.]+)\s+([0-9.]+)", mt, re.M)
    if not row:
        sys.exit(f"error: no sphere5 row in mngf_timing's output:\n{mt}")
    stab_ns, mngf1_us, g6_us = row.groups()
    eps = number(r"epsilon L1: \S+ \(.*?\), ([0-9.]+) us per evaluation", run([examples("eps_timing")]), "epsilon time")

    today = datetime.date.today().isoformat()
    tables = f"""<!-- measured: begin (written by docs/performance.py) -->
Measured {today} on {machine()}, one run of each command.

## Planning

| what | command | figure | target |
|---|---|---|---|
| `plan` with its defaults (sphere, smpso 100 x 50, stability and mngf, gravity6), 2 threads | `cargo run --release -- plan --no-db --threads 2` | {wall:.2f} s wall, the swarm {float(swarm):.2f} s, {feasible} feasible grasps | 1.5 s |
| the paper's experiment (pso 100 x 50, stability, `paper` contacts, sphere), one thread, median over 21 seeds | `cargo run --release --example paper_pso` | {paper} ms | 10 ms |
| SMPSO on ZDT1, 25,000 evaluations, one thread | `cargo run --release --example smpso_zdt1` | {zdt_ms} ms, HV {zdt_hv} | 50 ms |

## Geometry

| what | command | figure | target |
|---|---|---|---|
| forward kinematics of the human hand (15 DOF + wrist) | `cargo run --release --example foundation_speed` | {fk} us | 0.6 us |
| fingertip contacts, 5 fingers against the sphere | same | {tips} us | 1 us |
| fingertip contacts, 5 fingers against a 2,000-triangle mesh | same | {tips_mesh} us | 10 us |
| closing 5 fingers onto the sphere to first touch | same | {close} us | 20 us |
| closing 5 fingers onto the 2,000-triangle apple mesh | same | {close_mesh} us | |

## Quality metrics

| what | command | figure | target |
|---|---|---|---|
| stability index, 5 contacts | `cargo run --release --example mngf_timing` | {stab_ns} ns | 200 ns |
| mngf, one task wrench, 5 contacts on a sphere | same | {mngf1_us} us | 100 us |
| mngf, gravity6 (six SOCPs), 5 contacts on a sphere | same | {g6_us} us | 300 us |
| exact L1 epsilon, 5 contacts | `cargo run --release --example eps_timing` | {eps} us | 200 us |
<!-- measured: end -->"""
    with open(DOC) as f:
        doc = f.read()
    begin = doc.find("<!-- measured: begin")
    end = doc.find("<!-- measured: end -->")
    if begin < 0 or end < 0:
        sys.exit(f"error: {DOC}: the measured: begin and end markers are missing")
    doc = doc[:begin] + tables + doc[end + len("<!-- measured: end -->"):]
    with open(DOC, "w") as f:
        f.write(doc)
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
