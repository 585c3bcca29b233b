//! The search machinery of `realsearch` against independent computations: the reduced
//! parameterisation against its definition (section 4.3.1), the sensitivities dz/dP against
//! central finite differences of Newton re-solves, and Newton's verdicts.

use dgp_core::realsearch::{newton, parameter_count, robot, sensitivities, split_pair};
use dgp_core::taut::{solve_group, Method, SolveOptions};
use num_complex::Complex64 as C;

/// Reduced parameters of a 3-cable robot of the thesis' usual shape: base anchors about 0.8
/// apart (in units of rho_1), platform about 0.3, G below the platform plane.
fn three_cables() -> Vec<f64> {
    vec![
        1.05, 0.93, // rho_2, rho_3
        1.30, 0.05, // A_2 (x, z)
        0.60, 1.10, -0.04, // A_3
        0.45,  // B_2 (x)
        0.20, 0.40, // B_3 (x, y)
        0.20, 0.15, -0.12, // G
    ]
}

/// Every solution of the robot of p, as rows z = (x, q, lambda) in the reduced frame.
fn solutions(m: usize, p: &[f64]) -> Vec<Vec<C>> {
    let r = robot(m, p).unwrap();
    let group: Vec<usize> = (0..m).collect();
    let opts = SolveOptions {
        method: Method::Parameter,
        seed: 3,
        ..SolveOptions::default()
    };
    let report = solve_group(&r, &group, &opts).unwrap();
    assert!(report.complete, "the test robot must be solved completely");
    report
        .solutions
        .iter()
        .map(|s| {
            let mut z: Vec<C> = s.position.to_vec();
            z.extend(s.quaternion);
            z.extend(s.tensions.iter().zip(&r.lengths).map(|(t, rho)| t / rho));
            z
        })
        .collect()
}

#[test]
fn parameter_vector_follows_equation_4_54() {
    // (m - 1) lengths, 3m - 4 base and 3m - 6 platform coordinates (1 for m = 2), G
    assert_eq!(
        (2..=6).map(parameter_count).collect::<Vec<_>>(),
        vec![7, 13, 20, 27, 34]
    );
    let p = three_cables();
    let r = robot(3, &p).unwrap();
    assert_eq!(r.a[0], [0.0; 3]);
    assert_eq!(r.a[1], [1.30, 0.0, 0.05], "A_2 lies in the xz-plane");
    assert_eq!(r.b[0], [0.0; 3], "the platform frame is at B_1");
    assert_eq!(r.b[1], [0.45, 0.0, 0.0], "B_2 on the platform x-axis");
    assert_eq!(r.b[2], [0.20, 0.40, 0.0], "B_3 in the platform xy-plane");
    assert_eq!(r.g, [0.20, 0.15, -0.12]);
    assert_eq!(r.lengths, vec![1.0, 1.05, 0.93], "rho_1 = 1");
    assert_eq!(r.load, [0.0, 0.0, 1.0]);
    assert!(robot(3, &p[1..]).is_err(), "a vector of the wrong length is refused");
}

#[test]
fn sensitivities_match_finite_differences() {
    let (m, p) = (3, three_cables());
    let zs = solutions(m, &p);
    let jac = sensitivities(m, &p, &zs).unwrap();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for k in [0, 3, 7, 10, 12] {
        let (mut up, mut down) = (p.clone(), p.clone());
        up[k] += h;
        down[k] -= h;
        // first-order predictions as starts; Newton then lands on the same solutions at p +- h
        let start = |s: f64| -> Vec<Vec<C>> {
            zs.iter()
                .zip(&jac)
                .map(|(z, j)| (0..z.len()).map(|r| z[r] + j[(r, k)] * s).collect())
                .collect()
        };
        let plus = newton(m, &up, &start(h)).unwrap();
        let minus = newton(m, &down, &start(-h)).unwrap();
        for (i, j) in jac.iter().enumerate() {
            assert!(plus[i].converged && minus[i].converged);
            for r in 0..zs[i].len() {
                let fd = (plus[i].z[r] - minus[i].z[r]) / (2.0 * h);
                // canonical q signs agree on both sides for these small steps
                let err = (fd - j[(r, k)]).norm() / (1.0 + j[(r, k)].norm());
                worst = worst.max(err);
            }
        }
    }
    assert!(worst < 1e-5, "largest relative difference {worst}");
}

#[test]
fn newton_returns_the_solutions_and_their_kind() {
    let (m, p) = (3, three_cables());
    let zs = solutions(m, &p);
    // from starts perturbed by 1e-4, Newton converges back to each solution
    let perturbed: Vec<Vec<C>> = zs
        .iter()
        .map(|z| z.iter().map(|c| c + C::new(1e-4, -1e-4)).collect())
        .collect();
    let points = newton(m, &p, &perturbed).unwrap();
    let mut real = 0;
    for (z, pt) in zs.iter().zip(&points) {
        assert!(pt.converged, "residual {}", pt.residual);
        let d: f64 = z.iter().zip(&pt.z).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
        assert!(d < 1e-8 * (1.0 + z.iter().map(|c| c.norm()).fold(0.0, f64::max)));
        let imaginary = z.iter().map(|c| c.im.abs()).fold(0.0, f64::max);
        assert_eq!(pt.is_real, imaginary == 0.0 || imaginary < 1e-10);
        real += pt.is_real as usize;
    }
    assert_eq!(real % 2, 0, "real solutions come in an even number");
    // far from any solution Newton does not claim convergence
    let far = vec![vec![C::new(40.0, 3.0); 10]];
    assert!(!newton(m, &p, &far).unwrap()[0].converged);
}

#[test]
fn split_finds_nothing_real_near_a_well_separated_complex_pair() {
    let (m, p) = (3, three_cables());
    let zs = solutions(m, &p);
    let z = zs
        .iter()
        .find(|z| z[..7].iter().map(|c| c.im.abs()).sum::<f64>() > 0.1)
        .expect("a complex solution");
    assert!(split_pair(m, &p, z).unwrap().is_empty());
}

#[test]
fn repeated_newton_leaves_no_subnormal_parts() {
    // The search re-solves the same real solutions at every step: their imaginary parts, which
    // Newton squares each time, must end at zero rather than as ever smaller subnormals (on
    // which arithmetic is many times slower).
    let (m, p) = (3, three_cables());
    let mut zs: Vec<Vec<C>> = solutions(m, &p)
        .into_iter()
        .map(|z| z.iter().map(|c| c + C::new(0.0, 1e-9 * c.re.signum())).collect())
        .collect();
    for _ in 0..12 {
        zs = newton(m, &p, &zs).unwrap().into_iter().map(|pt| pt.z).collect();
    }
    let subnormal = zs
        .iter()
        .flatten()
        .filter(|c| c.re.is_subnormal() || c.im.is_subnormal())
        .count();
    let tiny = zs
        .iter()
        .flatten()
        .filter(|c| (c.im != 0.0 && c.im.abs() < 1e-150) || (c.re != 0.0 && c.re.abs() < 1e-150))
        .count();
    assert_eq!((subnormal, tiny), (0, 0));
}
