//! The algorithms as one value with their parameters ([`Method`]), and by name for command
//! lines and study files.
//!
//! ```
//! use graspswarm::benchmarks::Zdt;
//! use graspswarm::mopso::{Driver, Method, Termination};
//! let smpso = Method::from_name("smpso").unwrap().with_swarm_size(20);
//! assert_eq!(smpso.name(), "smpso");
//! let r = smpso.run(&Driver::new(Termination::iterations(3)), &Zdt::new(1), 1, &mut []);
//! assert_eq!(r.progress.evaluations, 80);
//! assert!(Method::from_name("nsga2").is_none());
//! ```

use super::{
    Algorithm, Driver, Mopso, MopsoParams, Observer, Omopso, OmopsoParams, Problem, Pso, PsoParams,
    RunResult, Smpso, SmpsoParams,
};
use serde::{Deserialize, Serialize};

/// The algorithm names [`Method::from_name`] knows.
pub const ALGORITHMS: [&str; 4] = ["pso", "smpso", "omopso", "mopso"];

/// An algorithm and its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "algorithm", rename_all = "lowercase")]
pub enum Method {
    /// The paper's single-objective PSO ([`Pso`]).
    Pso(PsoParams),
    /// SMPSO, Nebro et al. 2009 ([`Smpso`]).
    Smpso(SmpsoParams),
    /// OMOPSO, Sierra and Coello 2005 ([`Omopso`]).
    Omopso(OmopsoParams),
    /// MOPSO, Coello, Pulido and Lechuga 2004 ([`Mopso`]).
    Mopso(MopsoParams),
}

impl Default for Method {
    /// SMPSO with its defaults.
    fn default() -> Self {
        Method::Smpso(SmpsoParams::default())
    }
}

impl Method {
    /// The named algorithm with its default parameters (one of [`ALGORITHMS`]).
    pub fn from_name(name: &str) -> Option<Method> {
        Some(match name {
            "pso" => Method::Pso(PsoParams::default()),
            "smpso" => Method::Smpso(SmpsoParams::default()),
            "omopso" => Method::Omopso(OmopsoParams::default()),
            "mopso" => Method::Mopso(MopsoParams::default()),
            _ => return None,
        })
    }

    /// Its name, as [`Method::from_name`] takes it.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Pso(_) => "pso",
            Method::Smpso(_) => "smpso",
            Method::Omopso(_) => "omopso",
            Method::Mopso(_) => "mopso",
        }
    }

    /// Particles in the swarm.
    pub fn swarm_size(&self) -> usize {
        match self {
            Method::Pso(p) => p.swarm_size,
            Method::Smpso(p) => p.swarm_size,
            Method::Omopso(p) => p.swarm_size,
            Method::Mopso(p) => p.swarm_size,
        }
    }

    /// The same with `n` particles.
    pub fn with_swarm_size(mut self, n: usize) -> Method {
        match &mut self {
            Method::Pso(p) => p.swarm_size = n,
            Method::Smpso(p) => p.swarm_size = n,
            Method::Omopso(p) => p.swarm_size = n,
            Method::Mopso(p) => p.swarm_size = n,
        }
        self
    }

    /// Run it to the driver's termination from `seed`.
    pub fn run<P: Problem>(
        &self,
        driver: &Driver,
        problem: &P,
        seed: u64,
        observers: &mut [&mut dyn Observer],
    ) -> RunResult {
        fn go<A: Algorithm + Sync, P: Problem>(
            alg: A,
            (driver, problem, seed): (&Driver, &P, u64),
            observers: &mut [&mut dyn Observer],
        ) -> RunResult {
            driver.run(&alg, problem, seed, observers).1
        }
        let at = (driver, problem, seed);
        match self {
            Method::Pso(p) => go(Pso { params: p.clone() }, at, observers),
            Method::Smpso(p) => go(Smpso { params: p.clone() }, at, observers),
            Method::Omopso(p) => go(Omopso { params: p.clone() }, at, observers),
            Method::Mopso(p) => go(Mopso { params: p.clone() }, at, observers),
        }
    }
}

/// Run the named algorithm with `swarm_size` particles and, where it keeps one, an archive of
/// `archive_size`; its other parameters at their defaults. `None` for an unknown name.
pub fn run_named<P: Problem>(
    name: &str,
    swarm_size: usize,
    archive_size: usize,
    driver: &Driver,
    problem: &P,
    seed: u64,
    observers: &mut [&mut dyn Observer],
) -> Option<RunResult> {
    let mut m = Method::from_name(name)?.with_swarm_size(swarm_size);
    match &mut m {
        Method::Pso(_) => {}
        Method::Smpso(p) => p.archive_size = archive_size,
        Method::Omopso(p) => p.archive_size = archive_size,
        Method::Mopso(p) => p.archive_size = archive_size,
    }
    Some(m.run(driver, problem, seed, observers))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmarks::Zdt;
    use crate::mopso::Termination;

    /// Each name gives its algorithm, whose run is the one of the algorithm value itself.
    #[test]
    fn a_method_runs_its_algorithm() {
        let d = Driver::new(Termination::iterations(4));
        let zdt = Zdt::new(1);
        for name in ALGORITHMS {
            let m = Method::from_name(name).unwrap().with_swarm_size(12);
            assert_eq!(m.name(), name);
            assert_eq!(m.swarm_size(), 12);
            let r = m.run(&d, &zdt, 7, &mut []);
            let direct = match &m {
                Method::Smpso(p) => {
                    let a = Smpso { params: p.clone() };
                    d.run(&a, &zdt, 7, &mut []).1
                }
                Method::Pso(p) => d.run(&Pso { params: p.clone() }, &zdt, 7, &mut []).1,
                Method::Omopso(p) => d.run(&Omopso { params: p.clone() }, &zdt, 7, &mut []).1,
                Method::Mopso(p) => d.run(&Mopso { params: p.clone() }, &zdt, 7, &mut []).1,
            };
            assert_eq!(r.archive, direct.archive, "{name}");
            // 12 initial evaluations, then 12 per iteration.
            assert_eq!(r.progress.evaluations, 12 * 5, "{name}");
        }
        let json = serde_json::to_string(&Method::default()).unwrap();
        assert!(json.starts_with(r#"{"algorithm":"smpso""#), "{json}");
        assert_eq!(
            serde_json::from_str::<Method>(&json).unwrap(),
            Method::default()
        );
    }
}
