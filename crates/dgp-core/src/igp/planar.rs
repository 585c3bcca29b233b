//! Two cables (thesis section 4.1.1, after Carricato and Merlet): in equilibrium the two
//! cables and the load line lie in the vertical plane through A_1 and A_2, so the problem is
//! planar. In the plane frame (origin A_1, x horizontal towards A_2, z along the load) the
//! platform turns by theta about y in operation mode I (platform y' along y) or II (y'
//! against y), and equilibrium holds iff the 3 x 3 matrix of the in-plane wrenches is
//! singular, which is the quadratic
//!   p(X, Z) = e0 + e1 X + e2 Z + e3 X^2 + e4 X Z = 0      (4.5)
//! in the position (X, Z) of G, whose coefficients depend on theta. The four cases of
//! section 4.1.1 are a linear, a quadratic, a quartic (the stationary points of the distance
//! to a wanted position on p = 0) and, for the position assigned, a quartic in
//! tan((theta - theta0) / 2) per mode.

use crate::error::{DgpError, Result};
use num_complex::Complex64 as C;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Mode {
    I,
    II,
}

/// In-plane data (dimensionless): A_2 = (a2x, a2z), platform anchors (b_ix', b_iz') in the
/// platform's own plane frame.
#[derive(Clone, Copy, Debug)]
pub struct PlanarRobot {
    pub a2: [f64; 2],
    pub b: [[f64; 2]; 2],
}

/// The arms r_i = R(theta) b_i in the plane frame, for complex theta given by (cos, sin).
pub fn arms(robot: &PlanarRobot, mode: Mode, c: C, s: C) -> [[C; 2]; 2] {
    std::array::from_fn(|i| {
        let [bx, bz] = robot.b[i];
        match mode {
            Mode::I => [c * bx + s * bz, -s * bx + c * bz],
            Mode::II => [c * bx + s * bz, s * bx - c * bz],
        }
    })
}

/// Coefficients (e0, e1, e2, e3, e4) of p for the given arms.
pub fn coefficients(robot: &PlanarRobot, r: &[[C; 2]; 2]) -> [C; 5] {
    let a = [[0.0, 0.0], robot.a2];
    // u_i = a_ix - r_ix; the moment of cable i about G is k_i - r_iz X + r_ix Z.
    let u: [C; 2] = std::array::from_fn(|i| a[i][0] - r[i][0]);
    let k: [C; 2] = std::array::from_fn(|i| r[i][1] * u[i] - r[i][0] * (a[i][1] - r[i][1]));
    [
        u[0] * k[1] - u[1] * k[0],
        k[0] - k[1] + u[1] * r[0][1] - u[0] * r[1][1],
        u[0] * r[1][0] - u[1] * r[0][0],
        r[1][1] - r[0][1],
        r[0][0] - r[1][0],
    ]
}

pub fn evaluate(e: &[C; 5], x: C, z: C) -> C {
    e[0] + e[1] * x + e[2] * z + e[3] * x * x + e[4] * x * z
}

/// Cable tensions per unit length (lambda_1, lambda_2) for a load (0, q) along z at G = (X, Z):
/// the force balance, solved in the least-squares sense together with the moment balance.
pub fn lambdas(robot: &PlanarRobot, r: &[[C; 2]; 2], x: C, z: C, load: f64) -> [C; 2] {
    let a = [
        [C::from(0.0), C::from(0.0)],
        [C::from(robot.a2[0]), C::from(robot.a2[1])],
    ];
    let d: [[C; 2]; 2] = std::array::from_fn(|i| [a[i][0] - x - r[i][0], a[i][1] - z - r[i][1]]);
    let m: [C; 2] = std::array::from_fn(|i| r[i][1] * d[i][0] - r[i][0] * d[i][1]);
    // Rows: force x, force z, moment about G; right-hand side (0, -load, 0).
    let rows = [[d[0][0], d[1][0]], [d[0][1], d[1][1]], [m[0], m[1]]];
    let rhs = [C::from(0.0), C::from(-load), C::from(0.0)];
    // Normal equations with the plain transpose keep the result analytic in the data.
    let mut g = [[C::from(0.0); 2]; 2];
    let mut h = [C::from(0.0); 2];
    for (row, b) in rows.iter().zip(rhs) {
        for i in 0..2 {
            h[i] += row[i] * b;
            for j in 0..2 {
                g[i][j] += row[i] * row[j];
            }
        }
    }
    let det = g[0][0] * g[1][1] - g[0][1] * g[1][0];
    [
        (h[0] * g[1][1] - h[1] * g[0][1]) / det,
        (g[0][0] * h[1] - g[1][0] * h[0]) / det,
    ]
}

/// Roots of sum c_k t^k, highest degree with a coefficient above `rel` times the largest.
pub fn polynomial_roots(coefficients: &[C]) -> Vec<C> {
    let size = coefficients.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let mut c: Vec<C> = coefficients.to_vec();
    while c.len() > 1 && c.last().unwrap().norm() <= 1e-12 * size {
        c.pop();
    }
    let degree = c.len() - 1;
    if degree == 0 {
        return Vec::new();
    }
    let lead = c[degree];
    let companion = nalgebra::DMatrix::<C>::from_fn(degree, degree, |r, k| {
        if r == 0 {
            -c[degree - 1 - k] / lead
        } else if r == k + 1 {
            C::from(1.0)
        } else {
            C::from(0.0)
        }
    });
    let roots = nalgebra::Schur::new(companion)
        .eigenvalues()
        .expect("complex Schur form always has eigenvalues");
    // Newton polish on the polynomial itself.
    roots
        .iter()
        .map(|&t0| {
            let mut t = t0;
            for _ in 0..4 {
                let (mut p, mut dp) = (C::from(0.0), C::from(0.0));
                for &ck in c.iter().rev() {
                    dp = dp * t + p;
                    p = p * t + ck;
                }
                if dp.norm() == 0.0 {
                    break;
                }
                let step = p / dp;
                t -= step;
                if step.norm() <= 1e-15 * (1.0 + t.norm()) {
                    break;
                }
            }
            t
        })
        .collect()
}

/// Coefficients of a polynomial of degree <= `degree` from its values on a circle (inverse DFT).
pub fn interpolate(degree: usize, radius: f64, f: impl Fn(C) -> C) -> Vec<C> {
    let n = degree + 1;
    let nodes: Vec<C> = (0..n)
        .map(|k| C::from_polar(radius, std::f64::consts::TAU * k as f64 / n as f64))
        .collect();
    let values: Vec<C> = nodes.iter().map(|&t| f(t)).collect();
    (0..n)
        .map(|j| {
            let sum: C = (0..n)
                .map(|k| values[k] * C::from_polar(1.0, -std::f64::consts::TAU * (j * k) as f64 / n as f64))
                .sum();
            sum / (n as f64 * radius.powi(j as i32))
        })
        .collect()
}

/// A planar solution: theta as (cos, sin), G = (X, Z), tensions per unit length.
#[derive(Clone, Copy, Debug)]
pub struct PlanarSolution {
    pub mode: Mode,
    pub cos: C,
    pub sin: C,
    pub x: C,
    pub z: C,
    pub lambda: [C; 2],
}

fn solution(robot: &PlanarRobot, mode: Mode, cos: C, sin: C, x: C, z: C) -> PlanarSolution {
    let r = arms(robot, mode, cos, sin);
    PlanarSolution {
        mode,
        cos,
        sin,
        x,
        z,
        lambda: lambdas(robot, &r, x, z, 1.0),
    }
}

fn degenerate(what: &str) -> DgpError {
    DgpError::InvalidOption(format!("degenerate assignment: {what}"))
}

/// theta and X assigned: p is linear in Z (one solution).
pub fn angle_and_x(robot: &PlanarRobot, mode: Mode, theta: f64, x: f64) -> Result<Vec<PlanarSolution>> {
    let (c, s) = (C::from(theta.cos()), C::from(theta.sin()));
    let e = coefficients(robot, &arms(robot, mode, c, s));
    let x = C::from(x);
    let slope = e[2] + e[4] * x;
    let constant = e[0] + e[1] * x + e[3] * x * x;
    let size = e.iter().map(|v| v.norm()).fold(0.0, f64::max);
    if slope.norm() <= 1e-12 * size {
        return Err(degenerate(if constant.norm() <= 1e-12 * size {
            "every Z solves it: G moves freely on a line parallel to the load"
        } else {
            "no equilibrium has this orientation and x"
        }));
    }
    Ok(vec![solution(robot, mode, c, s, x, -constant / slope)])
}

/// theta and Z assigned: p is quadratic in X (two solutions).
pub fn angle_and_z(robot: &PlanarRobot, mode: Mode, theta: f64, z: f64) -> Result<Vec<PlanarSolution>> {
    let (c, s) = (C::from(theta.cos()), C::from(theta.sin()));
    let e = coefficients(robot, &arms(robot, mode, c, s));
    let z = C::from(z);
    let roots = polynomial_roots(&[e[0] + e[2] * z, e[1] + e[4] * z, e[3]]);
    if roots.is_empty() {
        return Err(degenerate(
            "p(X) vanishes identically or has no root: G moves on a line perpendicular to the load",
        ));
    }
    Ok(roots.into_iter().map(|x| solution(robot, mode, c, s, x, z)).collect())
}

/// theta and a wanted position (Xd, Zd): the stationary points of |G - Gd|^2 on p = 0, from
/// the Lagrangian; (X, Z) is linear in the multiplier mu, and p(X(mu), Z(mu)) D(mu)^2 is a
/// quartic. Returned with their distances, nearest first.
pub fn angle_and_nearest(
    robot: &PlanarRobot,
    mode: Mode,
    theta: f64,
    xd: f64,
    zd: f64,
) -> Result<Vec<(PlanarSolution, f64)>> {
    let (c, s) = (C::from(theta.cos()), C::from(theta.sin()));
    let e = coefficients(robot, &arms(robot, mode, c, s));
    let (xd, zd) = (C::from(xd), C::from(zd));
    // [2 + 2 mu e3, mu e4; mu e4, 2] (X, Z) = (2 Xd - mu e1, 2 Zd - mu e2)
    let parts = |mu: C| {
        let (g11, g12, g22) = (C::from(2.0) + e[3] * mu * 2.0, e[4] * mu, C::from(2.0));
        let (h1, h2) = (xd * 2.0 - e[1] * mu, zd * 2.0 - e[2] * mu);
        let det = g11 * g22 - g12 * g12;
        (h1 * g22 - g12 * h2, g11 * h2 - g12 * h1, det)
    };
    let quartic = interpolate(4, 1.0, |mu| {
        let (nx, nz, det) = parts(mu);
        e[0] * det * det + (e[1] * nx + e[2] * nz) * det + e[3] * nx * nx + e[4] * nx * nz
    });
    let mut out: Vec<(PlanarSolution, f64)> = polynomial_roots(&quartic)
        .into_iter()
        .map(|mu| {
            let (nx, nz, det) = parts(mu);
            let (x, z) = (nx / det, nz / det);
            let distance = ((x - xd) * (x - xd) + (z - zd) * (z - zd)).sqrt().re;
            (solution(robot, mode, c, s, x, z), distance)
        })
        .collect();
    if out.is_empty() {
        return Err(degenerate(
            "the equilibrium curve p = 0 is degenerate for this orientation",
        ));
    }
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok(out)
}

/// Offset of the half-angle substitution theta = THETA0 + 2 atan(t): t = infinity is then
/// theta = THETA0 + pi, which a generic robot does not meet, so no orientation (theta = pi
/// included) falls outside the quartic.
const THETA0: f64 = 0.723_606_797_749_979;

/// G = (X, Z) assigned: per mode, p (quadratic in cos, sin) becomes a quartic in t.
pub fn position(robot: &PlanarRobot, x: f64, z: f64) -> Result<Vec<PlanarSolution>> {
    let (x, z) = (C::from(x), C::from(z));
    let (c0, s0) = (THETA0.cos(), THETA0.sin());
    let angle = |t: C| {
        // cos and sin of 2 atan(t), times (1 + t^2)
        let (ch, sh) = (C::from(1.0) - t * t, t * 2.0);
        (ch * c0 - sh * s0, ch * s0 + sh * c0, C::from(1.0) + t * t)
    };
    let mut out = Vec::new();
    for mode in [Mode::I, Mode::II] {
        // p is homogeneous quadratic in (cos, sin, 1) scaled by (1 + t^2).
        let quartic = interpolate(4, 1.0, |t| {
            let (c, s, w) = angle(t);
            let e = coefficients(robot, &arms(robot, mode, c / w, s / w));
            evaluate(&e, x, z) * w * w
        });
        for t in polynomial_roots(&quartic) {
            let (c, s, w) = angle(t);
            out.push(solution(robot, mode, c / w, s / w, x, z));
        }
    }
    if out.is_empty() {
        return Err(degenerate("p vanishes for every orientation at this position"));
    }
    Ok(out)
}
