//! Identical, identically ordered results for any number of threads, and agreement of the
//! from-scratch method with the stored-start parameter homotopy.

use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::{solve_group, Method, SolveOptions, TautReport};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn in_pool(threads: usize, f: impl FnOnce() -> TautReport + Send) -> TautReport {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn fingerprint(r: &TautReport) -> Vec<u64> {
    r.solutions
        .iter()
        .chain(&r.zero_tension)
        .flat_map(|s| {
            s.position
                .iter()
                .chain(&s.quaternion)
                .chain(&s.tensions)
                .flat_map(|c| [c.re.to_bits(), c.im.to_bits()])
        })
        .collect()
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let robot = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(3));
    for group in [vec![0, 2], vec![1, 3, 5], vec![0, 1, 2, 4]] {
        let one = in_pool(1, || solve_group(&robot, &group, &SolveOptions::default()).unwrap());
        let two = in_pool(2, || solve_group(&robot, &group, &SolveOptions::default()).unwrap());
        assert!(one.complete);
        assert_eq!(fingerprint(&one), fingerprint(&two), "group {group:?}");
    }
}

#[test]
fn general_method_agrees_with_the_parameter_homotopy() {
    let robot = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(4));
    for group in [vec![0, 3], vec![0, 1, 2, 3, 4, 5]] {
        let param = solve_group(
            &robot,
            &group,
            &SolveOptions {
                method: Method::Parameter,
                ..Default::default()
            },
        )
        .unwrap();
        let general = solve_group(
            &robot,
            &group,
            &SolveOptions {
                method: Method::General,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(param.complete && general.complete && general.used_general);
        assert_eq!(param.found, general.found);
        for s in &param.solutions {
            let same = general.solutions.iter().any(|t| {
                (0..3).all(|k| (s.position[k] - t.position[k]).norm() < 1e-8 * (1.0 + s.position[k].norm()))
                    && (0..3).all(|r| (0..3).all(|c| (s.rotation[r][c] - t.rotation[r][c]).norm() < 1e-8))
            });
            assert!(
                same,
                "group {group:?}: a solution of the parameter homotopy is missing from the general solve"
            );
        }
    }
}
