//! Criterion benches for the swarm engine: a full SMPSO run on ZDT1 (target: 25,000
//! evaluations in at most 50 ms on one thread), archive insertion, crowding distance, and the
//! hypervolume of 100 points in 2 and 3 objectives.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use graspswarm::benchmarks::{Dtlz, Zdt};
use graspswarm::mopso::indicators::hypervolume;
use graspswarm::mopso::{crowding_distance, CrowdingArchive, Driver, Smpso, Solution, Termination};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let zdt1 = Zdt::new(1);
    let driver = Driver::new(Termination::evaluations(25_000));
    let mut g = c.benchmark_group("smpso");
    g.sample_size(20);
    g.bench_function("zdt1_25000_evaluations_1_thread", |b| {
        b.iter(|| driver.run(&Smpso::default(), black_box(&zdt1), 1, &mut []))
    });
    g.finish();

    // 100 points on the ZDT1 front, and random candidates around it.
    let front: Vec<Solution> = zdt1
        .front(100)
        .into_iter()
        .map(|f| Solution {
            x: vec![0.0; 30],
            f,
            cv: 0.0,
        })
        .collect();
    let mut seed = 9u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let candidates: Vec<Solution> = (0..1000)
        .map(|_| {
            let f1: f64 = rnd();
            Solution {
                x: vec![0.0; 30],
                f: vec![f1, 1.0 - f1.sqrt() + 0.02 * (rnd() - 0.5)],
                cv: 0.0,
            }
        })
        .collect();
    let mut full = CrowdingArchive::new(100);
    for s in &front {
        full.insert(s);
    }
    c.bench_function("archive/insert_1000_into_full_crowding_archive_100", |b| {
        b.iter(|| {
            let mut a = full.clone();
            for s in &candidates {
                a.insert(black_box(s));
            }
            a.len()
        })
    });
    let mut d = Vec::new();
    c.bench_function("archive/crowding_distance_100_points_2_objectives", |b| {
        b.iter(|| crowding_distance(black_box(&front), &mut d))
    });
    let f2: Vec<Vec<f64>> = front.iter().map(|s| s.f.clone()).collect();
    c.bench_function("indicators/hypervolume_100_points_2_objectives", |b| {
        b.iter(|| hypervolume(black_box(&f2), &[1.1, 1.1]))
    });
    let f3 = Dtlz::new(2).front(100);
    c.bench_function("indicators/hypervolume_100_points_3_objectives", |b| {
        b.iter(|| hypervolume(black_box(&f3), &[1.1, 1.1, 1.1]))
    });
}

criterion_group!(engine, benches);
criterion_main!(engine);
