//! Rigid motions of grasps with many close local minima: the search finds the same value.

use super::epsilon;
use super::support::Norm;
use super::testing::lcg;
use crate::contact::Contact;
use crate::math::Real;
use crate::quality::GraspContext;

mod motions {
    use super::*;
    use crate::math::{rpy, Iso3};
    use nalgebra as na;

    /// Forty rotations of each of two grasps with many close local minima: every value lies
    /// within 1e-6 of the smallest found. A regression test of the search effort: with half
    /// of it some of these rotations settle in local minima 1.6e-5 above (over 1,500 random
    /// motions, 6.8% and 2.5% of the values miss the smallest, by up to 3.7e-4; with the
    /// default effort 0.6% and 0.2%).
    #[test]
    fn rotations_agree_within_the_documented_tolerance() {
        for (tilt, mu) in [(0.3, 0.5), (0.1, 0.8)] {
            rotations_agree(&crate::contact::sphere_contacts(5, 0.03, tilt, mu));
        }
    }

    /// Rigid motions (translation, roll-pitch-yaw) of the two grasps above for which the
    /// search returned a local minimum (1.6e-5 and 3.7e-4 above the global one, found by
    /// `eps_misses`) before it stopped polishing starts that ended in a polished minimum's
    /// basin.
    #[test]
    fn motions_that_missed_the_global_minimum_find_it() {
        /// Tilt, mu, the global minimum, translation, roll-pitch-yaw.
        type Motion = (Real, Real, Real, [Real; 3], [Real; 3]);
        let cases: [Motion; 4] = [
            (
                0.3,
                0.5,
                0.3453941465068914,
                [
                    -0.2842251320890713,
                    0.025941931156169273,
                    -0.2515754943802401,
                ],
                [-0.48148709891310215, 0.356545439434806, 2.2292632888289763],
            ),
            (
                0.3,
                0.5,
                0.3453941465068914,
                [-0.3584645229427724, 0.4407665161719614, 0.2969566760946851],
                [-2.825182377083615, 0.759693641229485, -0.13469761756118803],
            ),
            (
                0.1,
                0.8,
                0.551581437712882,
                [-0.3199920502452477, 0.20752675005932486, 0.2077313656386548],
                [-1.377391858266548, -0.9440602510532569, -2.269297156854417],
            ),
            (
                0.1,
                0.8,
                0.551581437712882,
                [0.1456472282638266, -0.1591439142299299, 0.48958432769908233],
                [
                    -0.49698887674296977,
                    0.6503918041101042,
                    -2.8543024076374577,
                ],
            ),
        ];
        for (tilt, mu, global, t, a) in cases {
            let iso = Iso3::from_parts(
                na::Translation3::new(t[0], t[1], t[2]),
                rpy(a[0], a[1], a[2]),
            );
            let moved: Vec<Contact> = crate::contact::sphere_contacts(5, 0.03, tilt, mu)
                .iter()
                .map(|c| c.moved(&iso))
                .collect();
            let ctx = GraspContext::new(iso.translation.vector, 0.03);
            let e = epsilon(&moved, &ctx, Norm::L1).value;
            assert!(
                (e - global).abs() <= 1e-9 * global,
                "tilt {tilt}: {e} vs {global}"
            );
        }
    }

    fn rotations_agree(cs: &[Contact]) {
        let mut rnd = lcg(5);
        let values: Vec<f64> = (0..40)
            .map(|_| {
                let iso = Iso3::from_parts(
                    na::Translation3::new(0.2, -0.1, 0.5),
                    rpy(6.0 * rnd() - 3.0, 3.0 * rnd() - 1.5, 6.0 * rnd() - 3.0),
                );
                let moved: Vec<Contact> = cs.iter().map(|c| c.moved(&iso)).collect();
                epsilon(
                    &moved,
                    &GraspContext::new(iso.translation.vector, 0.03),
                    Norm::L1,
                )
                .value
            })
            .collect();
        let best = values.iter().copied().fold(f64::INFINITY, f64::min);
        for v in &values {
            assert!((v - best) / best <= 1e-6, "{v} vs {best}");
        }
    }
}
