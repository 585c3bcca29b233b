//! The indexed solution set finds exactly what a scan of every stored solution finds.

use dgp_core::model::pose::{first_occurrence, flip_quaternion, same_solution, PoseSet as SolutionSet};
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 11;

fn random_point(rng: &mut ChaCha8Rng, size: f64) -> SVector<C, N> {
    SVector::from_fn(|_, _| C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)) * size)
}

/// Points of very different sizes, each with near copies: just inside and just outside the
/// tolerance, and with the sign of q flipped.
fn clustered_points(rng: &mut ChaCha8Rng) -> Vec<SVector<C, N>> {
    let mut points = Vec::new();
    for _ in 0..120 {
        let size = 10f64.powf(rng.gen_range(-1.0..5.0));
        let p = random_point(rng, size);
        points.push(p);
        let scale = 1.0 + p.norm();
        for factor in [0.3e-6, 0.99e-6, 1.01e-6, 3e-6] {
            let mut d = random_point(rng, 1.0);
            d *= C::from(factor * scale / d.norm());
            let near = if rng.gen_bool(0.5) {
                p + d
            } else {
                flip_quaternion(&(p + d))
            };
            points.push(near);
        }
    }
    // in an order unrelated to the clusters
    for i in (1..points.len()).rev() {
        points.swap(i, rng.gen_range(0..=i));
    }
    points
}

#[test]
fn indexed_lookup_agrees_with_a_full_scan() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let points = clustered_points(&mut rng);
    let mut set = SolutionSet::<N>::default();
    let mut scanned: Vec<SVector<C, N>> = Vec::new();
    let (mut merged, mut kept) = (0, 0);
    for p in &points {
        let by_scan = scanned.iter().position(|q| same_solution(q, p));
        assert_eq!(set.find(p), by_scan);
        let existing = set.insert(*p);
        assert_eq!(existing, by_scan);
        if existing.is_none() {
            scanned.push(*p);
            kept += 1;
        } else {
            merged += 1;
        }
    }
    assert_eq!(set.points(), &scanned[..]);
    // both kinds of decision happened, or the test would prove nothing
    assert!(merged > 100 && kept > 200, "merged {merged}, kept {kept}");
}

#[test]
fn first_occurrence_points_to_the_earliest_equal_distinct_point() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let points = clustered_points(&mut rng);
    let owner = first_occurrence(&points);
    for (i, p) in points.iter().enumerate() {
        let expected = (0..i)
            .find(|&j| owner[j] == j && same_solution(&points[j], p))
            .unwrap_or(i);
        assert_eq!(owner[i], expected, "point {i}");
    }
    assert!(owner.iter().enumerate().any(|(i, &o)| o != i));
}

#[test]
fn shared_points_are_those_equal_to_another_point_of_the_list() {
    use continuation::endpoints::shared_points;
    use dgp_core::model::pose::QuaternionSign;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let points = clustered_points(&mut rng);
    let shared = shared_points::<QuaternionSign, N>(&points);
    let owner = first_occurrence(&points);
    for (i, p) in points.iter().enumerate() {
        // a point is shared when its distinct class holds another point
        let expected = points.iter().enumerate().any(|(j, _)| j != i && owner[j] == owner[i]);
        assert_eq!(shared[i], expected, "point {i}: {p:?}");
    }
    assert!(shared.iter().any(|&s| s) && shared.iter().any(|&s| !s));
}
