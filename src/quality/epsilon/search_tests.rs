//! The search against independent values: brute force, larger searches, the convex-concave
//! procedure run to convergence, and grasps whose status is known.

use super::descent::refine;
use super::params::SearchParams;
use super::polish::{exact, polish};
use super::search::search;
use super::support::{dot, support, Norm, V6};
use super::testing::lcg;
use super::{epsilon, ray_length, Epsilon};
use crate::contact::Contact;
use crate::math::Real;
use crate::quality::{contact_wrenches, ContactWrenches, GraspContext, QualityMetric, Status};

mod cases {
    use super::*;
    use crate::contact::ContactModel;
    use crate::math::{rpy, Iso3, Point3, Vec3};

    /// A contact as `(point, normal, mu, soft-finger gamma)`.
    type Spec = ([f64; 3], [f64; 3], f64, Option<f64>);

    /// Contacts from their specs.
    fn contacts_of(spec: &[Spec]) -> Vec<Contact> {
        (spec.iter().enumerate())
            .map(|(i, (p, n, mu, gamma))| Contact {
                point: Vec3::from(*p),
                normal: Vec3::from(*n),
                mu: *mu,
                finger: i,
                model: gamma.map_or(ContactModel::Hard, |gamma| ContactModel::Soft { gamma }),
                gap: 0.0,
            })
            .collect()
    }

    /// The smallest support value a search unlike the library's finds: 100,000 random unit
    /// directions (their own generator), then from each of the best 100 a derivative-free
    /// pattern search on the sphere (64 random trial steps a round, the step halved when none
    /// improves, down to 1e-10 rad). Each value is a support value, an upper bound of epsilon.
    fn brute_minimum(ws: &[ContactWrenches], norm: Norm) -> Real {
        let mut rnd = lcg(2024);
        let mut unit = |scale: Real| -> V6 {
            let mut u: V6 = std::array::from_fn(|_| scale * (2.0 * rnd() - 1.0));
            let l = dot(&u, &u).sqrt();
            u.iter_mut().for_each(|x| *x /= l);
            u
        };
        let mut samples: Vec<(Real, V6)> = (0..100_000)
            .map(|_| {
                let u = unit(1.0);
                (support(ws, &u, norm), u)
            })
            .collect();
        samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = Real::INFINITY;
        for &(mut h, mut u) in samples.iter().take(100) {
            let mut step = 0.05;
            while step > 1e-10 {
                let mut improved = false;
                for _ in 0..64 {
                    let d = unit(1.0);
                    let mut v: V6 = std::array::from_fn(|k| u[k] + step * d[k]);
                    let l = dot(&v, &v).sqrt();
                    v.iter_mut().for_each(|x| *x /= l);
                    let hv = support(ws, &v, norm);
                    if hv < h {
                        (h, u, improved) = (hv, v, true);
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            best = best.min(h);
        }
        best
    }

    /// Grasps where earlier searches missed the minimum: a five-contact grasp (two soft) whose
    /// Linf minimum the eta-steepest descent missed by 5.5% from 128 or 512 starts, and two
    /// whose L1 minima the search without kink cuts missed (by 4% and 0.65%). The search's
    /// value is a support value (the ray shot along its minimiser, an SOCP, reaches the same
    /// boundary) and agrees with the brute-force minimum of [`brute_minimum`]: the search is
    /// never above it by more than rounding, and the brute force comes within 0.1% of it (its
    /// pattern steps stall above the minimum where several pieces meet, 2e-6 relative on the
    /// Linf grasp and 8e-4 on the second L1 grasp).
    #[test]
    fn the_search_finds_the_minima_earlier_searches_missed() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let linf = contacts_of(&[
            (
                [
                    -0.016253857522996382,
                    -0.022271761751068493,
                    -0.011822890683998406,
                ],
                [0.43196400627135306, 0.7704362631996855, 0.46886571812503763],
                0.3283548277518544,
                None,
            ),
            (
                [
                    -0.020115514790243264,
                    -0.007080934698670955,
                    -0.02110038929775141,
                ],
                [0.6636054507373736, 0.3815505298320911, 0.6434648389278916],
                0.3786278154325235,
                Some(0.05),
            ),
            (
                [
                    -0.029714169133326016,
                    -0.00402655096435264,
                    -0.0009246837554353394,
                ],
                [
                    0.9829889703322926,
                    0.12872709928071044,
                    -0.13100388588066114,
                ],
                0.7324855803857777,
                None,
            ),
            (
                [
                    -0.02096020094612279,
                    0.01992580632962537,
                    -0.007976980532282553,
                ],
                [0.7987883762685521, -0.5947867710604814, 0.09036496505668772],
                0.7400068381894321,
                None,
            ),
            (
                [
                    0.02364438387120404,
                    0.018457916163986145,
                    -0.0004984398001816793,
                ],
                [
                    -0.7708947955182983,
                    -0.6264898812147855,
                    0.11502887888823823,
                ],
                0.5272899681312655,
                Some(0.05),
            ),
        ]);
        let l1_a = contacts_of(&[
            (
                [
                    0.017290113512440548,
                    0.004351525489720098,
                    0.024127084379162705,
                ],
                [
                    -0.5927720133222403,
                    -0.10385144154543123,
                    -0.7986464914534049,
                ],
                0.7004807726681224,
                Some(0.05),
            ),
            (
                [
                    -0.01554125242472364,
                    -0.024633528694951126,
                    -0.007187401276263968,
                ],
                [0.5865857340027534, 0.6902247448221386, 0.4236826386573621],
                0.683253452763461,
                None,
            ),
            (
                [
                    -0.013998107985235408,
                    -0.008478878200603255,
                    -0.025142823972120233,
                ],
                [0.43515099128631485, 0.22682590664673133, 0.8713171769547677],
                0.301334923922789,
                None,
            ),
            (
                [
                    0.017182269804338176,
                    0.022702868326841368,
                    0.009452479786015502,
                ],
                [-0.5737189677614484, -0.7358546132367988, -0.359672815498836],
                0.7627486546448197,
                Some(0.05),
            ),
        ]);
        let l1_b = contacts_of(&[
            (
                [
                    0.005739108048566524,
                    0.006672254607584016,
                    0.028680021918723368,
                ],
                [
                    -0.024978009733992355,
                    -0.23625410125086826,
                    -0.9713702171015298,
                ],
                0.3086025058839414,
                Some(0.05),
            ),
            (
                [
                    -0.011076352390405327,
                    -0.02049733359449791,
                    -0.01889904053753601,
                ],
                [0.5151293006489239, 0.6129199726010122, 0.5991418119274642],
                0.4765626154708679,
                None,
            ),
            (
                [
                    0.02724819982856891,
                    0.010123337838250604,
                    -0.00741981381943111,
                ],
                [
                    -0.9110882113319372,
                    -0.23961544020392725,
                    0.3354142393933947,
                ],
                0.4293509393852718,
                None,
            ),
            (
                [
                    -0.004064557652235894,
                    0.028664167202881265,
                    -0.007864152189328275,
                ],
                [
                    0.25532892665805124,
                    -0.9644018216006134,
                    0.06882053258342345,
                ],
                0.5974276692277458,
                None,
            ),
        ]);
        for (cs, norm) in [(linf, Norm::Linf), (l1_a, Norm::L1), (l1_b, Norm::L1)] {
            let r = epsilon(&cs, &ctx, norm);
            let (e, u) = (r.value, r.direction);
            let ws: Vec<ContactWrenches> = cs.iter().map(|c| contact_wrenches(c, &ctx)).collect();
            let brute = brute_minimum(&ws, norm);
            assert!(
                e <= brute * (1.0 + 1e-9),
                "{norm:?}: search {e} above brute force {brute}"
            );
            assert!(
                brute <= e * (1.0 + 1e-3),
                "{norm:?}: brute force {brute} against {e}"
            );
            let r = ray_length(&cs, &ctx, &u, norm).unwrap();
            assert!((r - e).abs() < 1e-6 * e, "{norm:?}: ray {r} vs {e}");
        }
    }

    /// A grasp whose wrench space's boundary passes through the origin (three contacts whose
    /// cones leave a wrench direction unresisted): descents approach zero without reaching
    /// it; the metric says it is not force closure, with the value 0.
    #[test]
    fn a_boundary_through_the_origin_is_not_force_closure() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let cs = contacts_of(&[
            (
                [
                    0.014431649264342875,
                    -0.012011189184089416,
                    0.02339783823123421,
                ],
                [-0.6229169354280844, 0.2735125140731621, -0.732915681509314],
                0.7335390721527842,
                None,
            ),
            (
                [
                    -0.02421237001890017,
                    -0.012293550654889301,
                    -0.012752636996462145,
                ],
                [0.8035229855434941, 0.31243171038107254, 0.5066924491756585],
                0.5121210798378528,
                None,
            ),
            (
                [
                    -0.012184585316302612,
                    -0.019698099860068947,
                    0.019066219934021907,
                ],
                [0.3105487189034338, 0.7975388968853845, -0.5171955153926611],
                0.47889555906966275,
                None,
            ),
        ]);
        let v = Epsilon(Norm::L1).evaluate(&cs, &ctx);
        assert_eq!(v.status, Status::NotForceClosure);
        assert_eq!(v.value, Some(0.0));
    }

    /// Random grasps: k contacts on a sphere, jittered normals, mixed friction and models.
    fn grasps() -> Vec<Vec<ContactWrenches>> {
        let mut rnd = lcg(11);
        let mut out = Vec::new();
        for g in 0..40 {
            let k = 3 + g % 3;
            let mu = 0.3 + 0.7 * rnd();
            let cs = crate::contact::sphere_contacts(k, 0.03, 0.6 * rnd() - 0.3, mu);
            let iso = Iso3::from_parts(
                nalgebra::Translation3::new(0.0, 0.0, 0.0),
                rpy(6.0 * rnd() - 3.0, 3.0 * rnd() - 1.5, 6.0 * rnd() - 3.0),
            );
            let soft = g % 4 == 3;
            let cs: Vec<Contact> = cs
                .iter()
                .map(|c| {
                    let jit = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 0.4;
                    Contact {
                        point: iso.transform_point(&Point3::from(c.point)).coords,
                        normal: (iso.rotation * c.normal + jit).normalize(),
                        model: if soft {
                            ContactModel::Soft { gamma: 0.02 }
                        } else {
                            c.model
                        },
                        ..*c
                    }
                })
                .collect();
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            out.push(cs.iter().map(|c| contact_wrenches(c, &ctx)).collect());
        }
        out
    }

    /// The default search against one with twice the samples and descents, 6 times the steps
    /// and 1.5 times the polishes, on random grasps: within 1e-6 relative.
    #[test]
    fn default_search_matches_a_much_larger_one() {
        let gs = grasps();
        let reference = SearchParams {
            samples: 8192,
            descents: 256,
            steps: 60,
            polishes: 24,
            spread: 0.0,
            ..SearchParams::l1()
        };
        for norm in [Norm::L1, Norm::Linf] {
            for w in gs.iter().take(16) {
                let r = search(w, norm, &reference).0;
                let v = search(w, norm, &SearchParams::for_norm(norm)).0;
                assert!(
                    v >= r * (1.0 - 1e-9) - 1e-12,
                    "{norm:?}: {v} below the reference {r}"
                );
                assert!(v - r <= 1e-6 * r.abs(), "{norm:?}: {v} vs reference {r}");
            }
        }
    }

    /// Every value the search returns, by whichever path (Newton's method, a pair direction,
    /// or the convex-concave rounds that stop when a round no longer lowers the value), is a
    /// local minimum to 1e-9: the procedure run to convergence from it does not improve it.
    #[test]
    fn every_result_is_a_local_minimum_of_the_convex_concave_procedure() {
        for norm in [Norm::L1, Norm::Linf] {
            for w in grasps().iter().take(24) {
                let (e, u) = search(w, norm, &SearchParams::for_norm(norm));
                if e <= 0.0 {
                    continue;
                }
                let (again, _) = polish(w, u, e, norm);
                assert!(again >= e * (1.0 - 1e-9), "{norm:?}: {again} below {e}");
            }
        }
    }

    /// From a descent's end the Newton polish (when a structure converges, most of the time)
    /// reaches a local minimum: the convex-concave procedure (a descent method, one Clarabel
    /// SOCP per step) started there does not improve it.
    #[test]
    fn newton_polish_reaches_a_local_minimum_on_the_boundary() {
        let gs = grasps();
        let dirs = crate::quality::ball_directions(256);
        let mut checked = 0;
        for norm in [Norm::L1, Norm::Linf] {
            for w in gs.iter().take(10) {
                let start = dirs
                    .iter()
                    .min_by(|a, b| support(w, a, norm).total_cmp(&support(w, b, norm)))
                    .unwrap();
                let (h, u) = refine(w, *start, norm, 10, &mut Default::default());
                if h <= 0.0 {
                    continue;
                }
                let Some((e, v)) = exact(w, &u, h, norm, &mut Default::default()) else {
                    continue;
                };
                assert!(e <= h * (1.0 + 1e-12));
                let (again, _) = polish(w, v, e, norm);
                assert!(again >= e * (1.0 - 1e-9), "{norm:?}: {again} below {e}");
                checked += 1;
            }
        }
        assert!(checked >= 10, "only {checked} of 20 polished by Newton");
    }
}
