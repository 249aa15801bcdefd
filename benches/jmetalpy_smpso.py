#!/usr/bin/env python3
"""jMetalPy's SMPSO on the same problems, seeds and settings as `graspswarm bench`.

    pip install jmetalpy
    python3 benches/jmetalpy_smpso.py [--runs 5] [--out target/jmetalpy]

Settings: swarm 100, CrowdingDistanceArchive(100), PolynomialMutation(1/n, 20), 25,000
evaluations; seeds 1..runs (numpy Generator and `random`). Each run's final leader archive is
written as `<out>/<problem>_<seed>.csv` with a header `f1,f2,...,x1,x2,...` (objectives as
jMetalPy computed them, then the decision variables), and its wall time to
`<out>/times.csv`. Score the fronts with the same indicators and reference fronts as
graspswarm: `cargo run --release --example score_fronts -- <out>`.
"""
import argparse
import os
import random
import time

import numpy as np
from jmetal.algorithm.multiobjective.smpso import SMPSO
from jmetal.operator.mutation import PolynomialMutation
from jmetal.problem import ZDT1, ZDT2, ZDT3, ZDT4, ZDT6
from jmetal.problem.multiobjective.dtlz import DTLZ1, DTLZ2, DTLZ3, DTLZ4, DTLZ5, DTLZ6, DTLZ7
from jmetal.util.archive import CrowdingDistanceArchive
from jmetal.util.termination_criterion import StoppingByEvaluations

PROBLEMS = {
    "zdt1": ZDT1, "zdt2": ZDT2, "zdt3": ZDT3, "zdt4": ZDT4, "zdt6": ZDT6,
    "dtlz1": DTLZ1, "dtlz2": DTLZ2, "dtlz3": DTLZ3, "dtlz4": DTLZ4, "dtlz5": DTLZ5,
    "dtlz6": DTLZ6, "dtlz7": DTLZ7,
}


def nvars(p):
    n = p.number_of_variables
    return n() if callable(n) else n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--evaluations", type=int, default=25000)
    ap.add_argument("--out", default="target/jmetalpy")
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "times.csv"), "w") as times:
        times.write("problem,seed,wall_s\n")
        for name in a.problems.split(","):
            for seed in range(1, a.runs + 1):
                random.seed(seed)
                np.random.seed(seed)
                problem = PROBLEMS[name]()
                alg = SMPSO(
                    problem=problem,
                    swarm_size=100,
                    mutation=PolynomialMutation(probability=1.0 / nvars(problem), distribution_index=20),
                    leaders=CrowdingDistanceArchive(100),
                    termination_criterion=StoppingByEvaluations(max_evaluations=a.evaluations),
                    rng=np.random.default_rng(seed),
                )
                t = time.perf_counter()
                alg.run()
                wall = time.perf_counter() - t
                front = alg.result()
                m = len(front[0].objectives)
                n = len(front[0].variables)
                with open(os.path.join(a.out, f"{name}_{seed}.csv"), "w") as f:
                    f.write(",".join([f"f{k + 1}" for k in range(m)] + [f"x{k + 1}" for k in range(n)]) + "\n")
                    for s in front:
                        f.write(",".join(repr(float(v)) for v in list(s.objectives) + list(s.variables)) + "\n")
                times.write(f"{name},{seed},{wall:.3f}\n")
                times.flush()
                print(f"{name} seed {seed}: {len(front)} points, {wall:.2f} s", flush=True)


if __name__ == "__main__":
    main()
