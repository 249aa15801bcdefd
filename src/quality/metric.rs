//! The metrics by name and by kind: [`Metric`] (typed, for objective lists), [`metric_names`]
//! and [`metric_by_name`] (for command lines, files and the database).

#[cfg(feature = "qhull")]
use super::linearized;
use super::{closure, epsilon, mngf, singular, stability, QualityMetric};
use serde::{Deserialize, Serialize};

/// The metrics by kind, for typed objective lists: `Metric::Stability` is the metric
/// [`metric_by_name`]`("stability")` gives.
///
/// ```
/// use graspswarm::quality::{Direction, Metric};
/// let m: Metric = "epsilon-linf".parse().unwrap();
/// assert_eq!(m, Metric::EpsilonLinf);
/// assert_eq!(m.to_string(), "epsilon-linf");
/// assert_eq!(m.metric().unwrap().direction(), Direction::Higher);
/// assert!("nope".parse::<Metric>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Metric {
    /// `stability`: the polygon stability index ([`stability`]).
    Stability,
    /// `mngf`: the max normal grasping force ([`mngf`]).
    Mngf,
    /// `epsilon-l1`: Ferrari-Canny with exact cones, L1 ([`epsilon`]).
    EpsilonL1,
    /// `epsilon-linf`: Ferrari-Canny with exact cones, L-infinity ([`epsilon`]).
    EpsilonLinf,
    /// `sigma-min`: the grasp matrix's smallest singular value ([`singular`]).
    SigmaMin,
    /// `isotropy`: `sigma_min / sigma_max` ([`singular`]).
    Isotropy,
    /// `force-closure`: 1 or 0 ([`closure`]).
    ForceClosure,
    /// `epsilon-l1-lin`: Ferrari-Canny on linearised cones through Qhull (only with the
    /// `qhull` feature; [`Metric::metric`] is `None` without it).
    EpsilonL1Lin,
}

impl Metric {
    /// Every metric kind, in [`metric_names`]' order.
    pub const ALL: [Metric; 8] = [
        Metric::Stability,
        Metric::Mngf,
        Metric::EpsilonL1,
        Metric::EpsilonLinf,
        Metric::SigmaMin,
        Metric::Isotropy,
        Metric::ForceClosure,
        Metric::EpsilonL1Lin,
    ];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Stability => "stability",
            Metric::Mngf => "mngf",
            Metric::EpsilonL1 => "epsilon-l1",
            Metric::EpsilonLinf => "epsilon-linf",
            Metric::SigmaMin => "sigma-min",
            Metric::Isotropy => "isotropy",
            Metric::ForceClosure => "force-closure",
            Metric::EpsilonL1Lin => "epsilon-l1-lin",
        }
    }

    /// The metric itself; `None` for one this build lacks (`epsilon-l1-lin` without `qhull`).
    pub fn metric(self) -> Option<Box<dyn QualityMetric>> {
        metric_by_name(self.name())
    }

    /// Every metric kind this build evaluates.
    pub fn available() -> Vec<Metric> {
        Metric::ALL
            .into_iter()
            .filter(|m| m.metric().is_some())
            .collect()
    }
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Metric {
    type Err = crate::Error;
    /// A metric this build evaluates, by name; an unknown name (or one of a feature not built)
    /// is [`crate::Error::UnknownName`].
    fn from_str(s: &str) -> crate::Result<Metric> {
        Metric::ALL
            .into_iter()
            .find(|m| m.name() == s && m.metric().is_some())
            .ok_or_else(|| crate::Error::UnknownName {
                kind: "metric",
                name: s.to_string(),
                known: metric_names().join(", "),
            })
    }
}

/// Names of every metric built without optional features.
pub const METRICS: [&str; 7] = [
    "stability",
    "mngf",
    "epsilon-l1",
    "epsilon-linf",
    "sigma-min",
    "isotropy",
    "force-closure",
];

/// Names of every metric in this build (with `epsilon-l1-lin` when the `qhull` feature is on).
pub fn metric_names() -> Vec<&'static str> {
    let mut v = METRICS.to_vec();
    if cfg!(feature = "qhull") {
        v.push("epsilon-l1-lin");
    }
    v
}

/// A metric by name.
pub fn metric_by_name(name: &str) -> Option<Box<dyn QualityMetric>> {
    Some(match name {
        "stability" => Box::new(stability::Stability),
        "mngf" => Box::new(mngf::Mngf),
        "sigma-min" => Box::new(singular::SigmaMin),
        "isotropy" => Box::new(singular::Isotropy),
        "force-closure" => Box::new(closure::ForceClosure),
        "epsilon-l1" => Box::new(epsilon::Epsilon(epsilon::Norm::L1)),
        "epsilon-linf" => Box::new(epsilon::Epsilon(epsilon::Norm::Linf)),
        #[cfg(feature = "qhull")]
        "epsilon-l1-lin" => Box::new(linearized::EpsilonLinearized::default()),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each kind is the metric of its name, in `metric_names`' order, and round-trips
    /// through its name and serde.
    #[test]
    fn kinds_and_names_agree() {
        let names: Vec<&str> = Metric::available().iter().map(|m| m.name()).collect();
        assert_eq!(names, metric_names());
        for m in Metric::available() {
            assert_eq!(m.metric().unwrap().name(), m.name());
            assert_eq!(m.name().parse::<Metric>().unwrap(), m);
            let json = serde_json::to_string(&m).unwrap();
            assert_eq!(json, format!("\"{}\"", m.name()));
        }
        assert_eq!(Metric::ALL.len(), METRICS.len() + 1);
    }
}
