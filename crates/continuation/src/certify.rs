//! Certified end points: Krawczyk's test in ball arithmetic on the system's own formula.
//!
//! For an approximate solution c of F(z; p) = 0, a box X (the product of the discs of radius
//! r around the c_i) and a fixed matrix Y (the inverse of the Jacobian at c), the Krawczyk
//! operator K(X) = c - Y F(c) + (I - Y F'(X)) (X - c), evaluated in complex ball arithmetic
//! with rigorous rounding bounds (`numbers::ball`), contains every solution in X. If K(X)
//! lies in the interior of X, X holds exactly one solution, and it is nonsingular (Krawczyk
//! 1969; Rump, "Verification methods", Acta Numerica 2010, section 8, for the argument in
//! any inclusion arithmetic, discs included). F(c) is the generic formula evaluated on
//! balls and F'(X) the system's Jacobian on balls (`System::affine_jacobian_on`: by default
//! that formula on jets of balls), so the certificate is about the system as written, at
//! the parameters given (which are doubles: a rounded input is certified as rounded).
//!
//! * Realness: for real parameters F(conj z) = conj F(z), so the conjugate of the unique
//!   solution in a box that conjugation maps onto itself (centred on the real space) is a
//!   solution in the same box, hence the same one: the solution is real.
//! * Distinct solutions: boxes that are pairwise disjoint, also from the images of the
//!   others under the system's symmetry (the symmetry changes signs of coordinates, so it
//!   maps a box to a box of the same radius), hold distinct solution classes.
//!
//! Two tiers: the test in double-precision balls around the reported point, and where that
//! fails (condition numbers above about 1e8, where the residual's rounding at the point
//! outgrows the box), again around the point refined by Newton's method in double-double
//! arithmetic, with F(c), F'(X), Y and I - Y F'(X) all in double-double balls
//! (`numbers::ball::BallDD`), up to condition numbers of about 1e28. The second tier's box
//! is centred on the refined point rounded to doubles and covers the proven box around it.
//!
//! Boxes are per coordinate: the disc around c_i has radius r (1 + |c_i|), so that a
//! solution whose coordinates differ in size by many orders (tensions of 1e5 beside
//! positions of 1) is held in a box that is small relative to each coordinate, not to the
//! largest. A box is only accepted up to r = `MAX_RADIUS`: the certificate says that its
//! centre is within that distance of a solution in every coordinate, so a point that is
//! merely near a solution (a Newton step of 1e-6 away) is not certified. The centre is the
//! point to report: it is the end point itself, its real part, or (second tier) the end
//! point refined in double-double arithmetic.

use crate::endpoints::{SolutionSet, Symmetry};
use crate::linalg::Lu;
use crate::multiplicity::certify_multiplicity;
use crate::newton::{newton, Code, Measure, Rules};
use crate::numbers::ball::{Ball, BallDD};
use crate::numbers::double_double::{solve_dd, solve_dd_columns, ComplexDD, DoubleDouble};
use crate::numbers::Ring;
use crate::system::{homogeneous_box, System};
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rayon::prelude::*;

/// Largest accepted radius of a certified box in each coordinate, relative to 1 + |c_i|.
pub const MAX_RADIUS: f64 = 1e-8;
/// Inflations of the box tried after the first radius, each by this factor.
const INFLATIONS: usize = 3;
const INFLATION: f64 = 8.0;

/// A box proven to hold exactly one solution.
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate<const N: usize> {
    /// The box's centre: the point to report (the end point, its real part for a real
    /// solution, or the end point refined in double-double arithmetic).
    pub centre: SVector<C, N>,
    /// Radius of the disc around each coordinate of the centre.
    pub radii: SVector<f64, N>,
    /// The box is centred on the real space and the parameters are real: the solution is real.
    pub real: bool,
    /// Solutions in the box counted with multiplicity: 1 for Krawczyk's test (one
    /// nonsingular solution), k for a region around a singular solution
    /// (`multiplicity::certify_multiplicity`).
    pub multiplicity: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Certification<const N: usize> {
    Certified(Certificate<N>),
    /// Why the test could not prove a solution near the point.
    NotCertified(String),
}

impl<const N: usize> Certificate<N> {
    /// The largest radius over the coordinates.
    pub fn radius(&self) -> f64 {
        self.radii.max()
    }

    /// Whether z lies in the box (each coordinate within its radius of the centre's).
    pub fn contains(&self, z: &SVector<C, N>) -> bool {
        (0..N).all(|k| (z[k] - self.centre[k]).norm() <= self.radii[k])
    }
}

impl<const N: usize> Certification<N> {
    pub fn certificate(&self) -> Option<&Certificate<N>> {
        match self {
            Certification::Certified(c) => Some(c),
            Certification::NotCertified(_) => None,
        }
    }
}

/// Outcome of one Krawczyk test.
enum Test {
    Inside,
    /// K(X) not inside X: a larger box may still pass.
    Outside,
    NotFinite,
}

/// Krawczyk's test on the box of radii rho around c, with y = F'(c)^-1 and Y F(c) enclosed.
fn krawczyk<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    coefficients: &S::Coefficients<C>,
    centre: &SVector<C, N>,
    y: &nalgebra::SMatrix<C, N, N>,
    yf: &[Ball; N],
    rho: &[f64; N],
) -> Test {
    // F'(X) over the box (jac[k][row]: column k)
    let z: [Ball; N] = std::array::from_fn(|i| Ball::new(centre[i], rho[i]));
    let jac = system.affine_jacobian_on(&z, coefficients);
    // With X_j - c_j the disc of radius rho_j around 0, K_i lies in the disc around
    // c_i - (Y f)_i of radius sum_j |M_ij| rho_j, M = I - Y F'(X) (Rump's form of the test). |M_ij| is bounded
    // from the midpoints and radii of F'(X): M_ij = delta_ij - sum_l Y_il mid_lj, computed
    // in doubles with its rounding bounded by (N + 4) 3u sum_l |Y_il| |mid_lj| (+ 1 for the
    // delta), plus sum_l |Y_il| rad_lj for the balls' radii. |.| is the 1-norm throughout.
    let u = f64::EPSILON / 2.0;
    let abs1 = |c: C| c.re.abs() + c.im.abs();
    for i in 0..N {
        let mut row = 0.0;
        for (j, column) in jac.iter().enumerate() {
            let (mut product, mut size, mut spread) = (C::new(0.0, 0.0), 0.0, 0.0);
            for (l, entry) in column.iter().enumerate() {
                let yl = y[(i, l)];
                product += yl * entry.mid;
                size += abs1(yl) * abs1(entry.mid);
                spread += abs1(yl) * entry.rad;
            }
            let m = C::new(if i == j { 1.0 } else { 0.0 }, 0.0) - product;
            row += (abs1(m) + spread + (N as f64 + 4.0) * 3.0 * u * (size + 1.0)) * rho[j];
        }
        // the sums above, of nonnegative terms, are off by at most (3N + 10) u relative
        let row = row * (1.0 + (4 * N + 20) as f64 * u) + f64::MIN_POSITIVE;
        // K_i - c_i lies in the disc of radius |Y f|_i + row around 0
        let reach = (yf[i].mag() + row) * (1.0 + 2.0 * u);
        if !reach.is_finite() || !row.is_finite() {
            return Test::NotFinite;
        }
        if reach * (1.0 + 2.0 * u) >= rho[i] {
            return Test::Outside;
        }
    }
    Test::Inside
}

/// Certify one point: try the real box first when the parameters are real and the point is
/// real to within the largest radius, then the box around the point itself.
pub fn certify<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
    real_parameters: bool,
) -> Certification<N> {
    if !z.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
        return Certification::NotCertified("the point is not finite".into());
    }
    let real = real_parameters && z.iter().all(|c| c.im.abs() < MAX_RADIUS * (1.0 + c.norm()));
    if real {
        let centre = z.map(|c| C::new(c.re, 0.0));
        if let Ok(radii) = certify_at(system, &centre, p) {
            return Certification::Certified(Certificate {
                centre,
                radii,
                real: true,
                multiplicity: 1,
            });
        }
    }
    let reason = match certify_at(system, z, p) {
        Ok(radii) => {
            return Certification::Certified(Certificate {
                centre: *z,
                radii,
                real: false,
                multiplicity: 1,
            })
        }
        Err(reason) => reason,
    };
    // Double precision ran out (the residual's rounding at the point, about the condition
    // number times u, exceeds what a box of a usable size absorbs): again around a centre
    // refined in double-double arithmetic, with its residual enclosed in double-double balls.
    if real {
        if let Ok(c) = certify_extended(system, z, p, true) {
            return Certification::Certified(c);
        }
    }
    match certify_extended(system, z, p, false) {
        Ok(c) => Certification::Certified(c),
        Err(extended) => Certification::NotCertified(format!("{reason}; {extended}")),
    }
}

/// a + b rounded upwards (both nonnegative).
fn upward_sum(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        a
    } else {
        (a + b) * (1.0 + f64::EPSILON)
    }
}

/// Iterations of the double-double Newton refinement of a centre.
const EXTENDED_NEWTON: usize = 6;

/// The point refined by Newton's method in double-double arithmetic (residual, Jacobian and
/// solve), kept on the real space when `real`; None when a Jacobian is singular.
fn refine_extended<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    coefficients: &S::Coefficients<C>,
    z: &SVector<C, N>,
    real: bool,
) -> Option<[ComplexDD; N]> {
    let on_real = |c: C| if real { C::new(c.re, 0.0) } else { c };
    let start: [ComplexDD; N] = std::array::from_fn(|i| ComplexDD::new(on_real(z[i])));
    let one = ComplexDD::new(C::new(1.0, 0.0));
    // an update at double-double rounding: the next ones would only repeat it; the point
    // is the centre whatever the last update (Krawczyk's test judges it)
    let rules = Rules::plain(EXTENDED_NEWTON, 1e-30, Measure::Mixed);
    let outcome = newton(start, &rules, |c| {
        let f = system.equations(&homogeneous_box::<ComplexDD, N, N1>(*c, one), coefficients);
        let mut step = solve_dd(
            system.affine_jacobian_on(c, coefficients),
            std::array::from_fn(|i| -f[i]),
        )?;
        if real {
            // the start is real: real updates keep it so
            step.iter_mut().for_each(|v| v.im = DoubleDouble::new(0.0));
        }
        Some(step)
    });
    (outcome.code != Code::Singular).then_some(outcome.point)
}

/// Krawczyk's test around the double-double refinement c of z, everything in double-double
/// arithmetic: F(c) and F'(X) in double-double balls, Y the inverse of the double-double
/// Jacobian at c, M = I - Y F'(X) in double-double balls. Rounding then enters at about
/// u^2 times the condition number, so points of condition up to about 1e28 can pass. The
/// certificate's box is centred on c rounded to doubles and covers the proven box around c;
/// the point z itself must lie within `MAX_RADIUS` of c (relative, in each coordinate).
fn certify_extended<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
    real: bool,
) -> Result<Certificate<N>, String> {
    let fail = |why: &str| Err(format!("{why} in double-double ball arithmetic"));
    let coefficients = system.coefficients(p, p, |c, _| c);
    let Some(c) = refine_extended(system, &coefficients, z, real) else {
        return fail("a Jacobian is singular");
    };
    let rounded = SVector::<C, N>::from_fn(|i, _| c[i].to_c());
    if !rounded.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
        return fail("the refined point is not finite");
    }
    // |c_i - rounded_i| and |z_i - c_i|, bounded above in doubles, relative to 1 + |c_i|
    let slack: [f64; N] = std::array::from_fn(|i| (c[i].re.lo.abs() + c[i].im.lo.abs()) * (1.0 + 4.0 * f64::EPSILON));
    let scale: [f64; N] = std::array::from_fn(|i| 1.0 + c[i].to_c().norm());
    let moved = (0..N)
        .map(|i| ((z[i] - rounded[i]).norm() + slack[i]) * (1.0 + 4.0 * f64::EPSILON) / scale[i])
        .fold(0.0, f64::max);
    if moved > MAX_RADIUS {
        return Err(format!(
            "the point is not within {MAX_RADIUS:.0e} of a solution (it is {moved:.1e} from the refined one)"
        ));
    }
    // Y: the inverse of the double-double Jacobian at c, column by column
    let affine_jac = system.affine_jacobian_on(&c, &coefficients);
    let identity: [[ComplexDD; N]; N] =
        std::array::from_fn(|l| std::array::from_fn(|i| ComplexDD::new(C::new(if i == l { 1.0 } else { 0.0 }, 0.0))));
    let Some(inverse) = solve_dd_columns(affine_jac, identity) else {
        return fail("the Jacobian is singular");
    };
    let y: [[BallDD; N]; N] = std::array::from_fn(|i| std::array::from_fn(|l| BallDD::point(inverse[l][i]))); // y[i][l]: row i
    if !y.iter().flatten().all(|b| b.is_finite()) {
        return fail("the Jacobian is numerically singular");
    }
    let one = BallDD::constant(C::new(1.0, 0.0));
    let point: [BallDD; N] = std::array::from_fn(|i| BallDD::point(c[i]));
    let f = system.equations(&homogeneous_box::<BallDD, N, N1>(point, one), &coefficients);
    let yf: [BallDD; N] =
        std::array::from_fn(|i| (0..N).fold(BallDD::constant(C::new(0.0, 0.0)), |sum, j| sum + y[i][j] * f[j]));
    let step = yf.iter().map(|b| b.mag()).fold(0.0, f64::max);
    if !step.is_finite() {
        return fail("the residual is not finite");
    }
    // the box's radii follow the coordinates' sizes, r s_i (see the module comment)
    let step = (0..N).map(|i| yf[i].mag() / scale[i]).fold(0.0, f64::max);
    let mut r = (4.0 * step).max(1e-30);
    for attempt in 0..=2 * INFLATIONS {
        if (0..N).any(|i| r * scale[i] + slack[i] > MAX_RADIUS * scale[i]) {
            break;
        }
        // F'(X) over the box around c, then the rows of |I - Y F'(X)| weighted by the radii
        let x: [BallDD; N] = std::array::from_fn(|i| BallDD {
            mid: c[i],
            rad: r * scale[i],
        });
        let jac = system.affine_jacobian_on(&x, &coefficients);
        let mut widest: f64 = 0.0;
        let mut inside = true;
        for i in 0..N {
            let mut row = 0.0;
            for j in 0..N {
                let product = (0..N).fold(BallDD::constant(C::new(0.0, 0.0)), |sum, l| sum + y[i][l] * jac[j][l]);
                let m = BallDD::constant(C::new(if i == j { 1.0 } else { 0.0 }, 0.0)) - product;
                row += m.mag() * scale[j];
            }
            // nonnegative sums in round-to-nearest: off by at most N u relative
            let row = row * (1.0 + (N + 4) as f64 * f64::EPSILON) / scale[i];
            let reach = (yf[i].mag() / scale[i] + r * row) * (1.0 + 4.0 * f64::EPSILON);
            if !reach.is_finite() {
                return fail("ball evaluation overflowed");
            }
            widest = widest.max(row);
            inside &= reach < r;
        }
        if inside {
            let radii = SVector::from_fn(|i, _| upward_sum(r * scale[i] * (1.0 + f64::EPSILON), slack[i]));
            let centre = if real {
                rounded.map(|v| C::new(v.re, 0.0))
            } else {
                rounded
            };
            return Ok(Certificate {
                centre,
                radii,
                real,
                multiplicity: 1,
            });
        }
        // Near a singular point |M| grows like kappa r: the test passes for step + kappa r^2
        // < r, between the roots of that quadratic; aim at their geometric mean sqrt(step /
        // kappa) once, else widen the box (|M| dominated by a part that does not shrink).
        let kappa = widest / r;
        r = if attempt == 0 && 4.0 * kappa * step < 1.0 && widest > 1.0 {
            (step / kappa).sqrt()
        } else {
            r * INFLATION * INFLATION
        };
    }
    fail("Krawczyk's test fails")
}

/// The radii of a certified box around `centre`, or why there is none within `MAX_RADIUS`.
fn certify_at<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    centre: &SVector<C, N>,
    p: &S::Params,
) -> Result<SVector<f64, N>, String> {
    let coefficients = system.coefficients(p, p, |c, _| c);
    let (_, jac) = system.residual_and_jacobian(centre, p);
    let Some(lu) = Lu::new(jac) else {
        return Err("the Jacobian is singular at the point".into());
    };
    let y = lu.inverse();
    if !y.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
        return Err("the Jacobian is numerically singular at the point".into());
    }
    // F(c) enclosed, and Y F(c): the Newton step, whose size the box must exceed
    let point: [Ball; N] = std::array::from_fn(|i| Ball::point(centre[i]));
    let f = system.equations(
        &homogeneous_box::<Ball, N, N1>(point, Ball::point(C::new(1.0, 0.0))),
        &coefficients,
    );
    let yf: [Ball; N] =
        std::array::from_fn(|i| (0..N).fold(Ball::point(C::new(0.0, 0.0)), |sum, j| sum + f[j] * y[(i, j)]));
    // the box's radii follow the coordinates' sizes, r s_i (see the module comment)
    let scale: [f64; N] = std::array::from_fn(|i| 1.0 + centre[i].norm());
    let step = (0..N).map(|i| yf[i].mag() / scale[i]).fold(0.0, f64::max);
    if !step.is_finite() {
        return Err("the residual is not finite at the point".into());
    }
    if step > 0.5 * MAX_RADIUS {
        return Err(format!(
            "the point is not within {MAX_RADIUS:.0e} of a solution (Newton step {step:.1e})"
        ));
    }
    // the smallest box that can contain K(X): a little more than the step, and above rounding
    let mut r = (4.0 * step).max(1e-13);
    for _ in 0..=INFLATIONS {
        if r > MAX_RADIUS {
            break;
        }
        let rho: [f64; N] = std::array::from_fn(|i| r * scale[i]);
        match krawczyk(system, &coefficients, centre, &y, &yf, &rho) {
            Test::Inside => return Ok(SVector::from(rho)),
            Test::NotFinite => return Err("ball evaluation overflowed".into()),
            Test::Outside => r *= INFLATION,
        }
    }
    let condition =
        jac.iter().map(|c| c.norm()).fold(0.0, f64::max) * y.iter().map(|c| c.norm()).fold(0.0, f64::max) * N as f64;
    Err(format!(
        "Krawczyk's test fails in double-precision ball arithmetic (condition ~{condition:.0e})"
    ))
}

/// Whether two boxes are disjoint: in some coordinate the discs' centres are farther apart
/// than the sum of the radii (a lower bound of the distance against an upper bound of the
/// sum, so that touching boxes count as overlapping).
fn disjoint<const N: usize>(a: &SVector<C, N>, ra: &SVector<f64, N>, b: &SVector<C, N>, rb: &SVector<f64, N>) -> bool {
    (0..N).any(|k| {
        (a[k] - b[k]).norm_sqr() * (1.0 - 16.0 * f64::EPSILON)
            > (ra[k] + rb[k]) * (ra[k] + rb[k]) * (1.0 + 16.0 * f64::EPSILON)
    })
}

/// For each point, the index of another point equal to its complex conjugate (modulo the
/// symmetry), if any; real points have none.
fn conjugate_partners<Sym: Symmetry<N>, const N: usize>(points: &[SVector<C, N>]) -> Vec<Option<usize>> {
    let mut set = SolutionSet::<N, Sym>::default();
    let mut original = Vec::new(); // index in `points` of each distinct point
    for (i, z) in points.iter().enumerate() {
        if set.insert(*z).is_none() {
            original.push(i);
        }
    }
    points
        .iter()
        .enumerate()
        .map(|(i, z)| {
            let j = original[set.find(&z.map(|c| c.conj()))?];
            (j != i).then_some(j)
        })
        .collect()
}

/// The certificates of a set of points, and the pairs whose boxes are not disjoint.
#[derive(Clone, Debug)]
pub struct SetCertification<const N: usize> {
    pub certifications: Vec<Certification<N>>,
    /// Pairs (i, j), i < j, of certified points whose boxes (or that of one and the
    /// symmetric image of the other) overlap: possibly one solution counted twice.
    pub overlapping: Vec<(usize, usize)>,
}

impl<const N: usize> SetCertification<N> {
    /// Points proven to be distinct solutions: certified and in no overlapping pair.
    pub fn distinct_certified(&self) -> usize {
        (0..self.certifications.len()).filter(|&i| self.is_distinct(i)).count()
    }

    /// Whether point i is proven a solution distinct from the others' (certified, and in
    /// no overlapping pair).
    pub fn is_distinct(&self, i: usize) -> bool {
        self.certifications[i].certificate().is_some() && !self.overlapping.iter().any(|&(a, b)| a == i || b == i)
    }

    pub fn real_certified(&self) -> usize {
        self.certifications
            .iter()
            .filter(|c| c.certificate().is_some_and(|c| c.real))
            .count()
    }
}

/// A box's centre, the centre's image under the symmetry, and the box's radii.
type CentreImageRadii<const N: usize> = (SVector<C, N>, SVector<C, N>, SVector<f64, N>);

/// Certify every point (in parallel) and check that their boxes are pairwise disjoint,
/// modulo the system's symmetry.
pub fn certify_set<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    points: &[SVector<C, N>],
    p: &S::Params,
    real_parameters: bool,
) -> SetCertification<N> {
    certify_ends(system, points, &vec![1; points.len()], p, real_parameters)
}

/// One point's certificate: Krawczyk's test for a simple end point, a region holding
/// `multiplicity` solutions for the end point of several paths.
fn certify_end<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    multiplicity: usize,
    p: &S::Params,
    real_parameters: bool,
) -> Certification<N> {
    if multiplicity == 1 {
        return certify(system, z, p, real_parameters);
    }
    match certify_multiplicity(system, z, p, multiplicity) {
        Ok(region) => Certification::Certified(Certificate {
            centre: region.centre,
            radii: region.radii,
            real: false,
            multiplicity,
        }),
        Err(why) => Certification::NotCertified(why),
    }
}

/// `certify_set` for end points each reached by `multiplicities[i]` paths: the end point
/// of one path gets Krawczyk's test, that of several a region proven to hold that many
/// solutions counted with multiplicity; all boxes pairwise disjoint modulo the symmetry.
pub fn certify_ends<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    points: &[SVector<C, N>],
    multiplicities: &[usize],
    p: &S::Params,
    real_parameters: bool,
) -> SetCertification<N> {
    // At real parameters the conjugate of a certified box is a certified box of the
    // conjugate solution: one certificate serves both points of a conjugate pair.
    let partner = if real_parameters {
        conjugate_partners::<S::Symmetry, N>(points)
    } else {
        vec![None; points.len()]
    };
    let mut certifications: Vec<Certification<N>> = points
        .par_iter()
        .enumerate()
        .map(|(i, z)| match partner[i] {
            Some(j) if j < i => Certification::NotCertified(String::new()), // filled from j below
            _ => certify_end(system, z, multiplicities[i], p, real_parameters),
        })
        .collect();
    for i in 0..points.len() {
        let Some(j) = partner[i].filter(|&j| j < i) else {
            continue;
        };
        certifications[i] = match &certifications[j] {
            Certification::Certified(c) => {
                let conjugate = c.centre.map(|v| v.conj());
                // the centre nearest the reported point: the conjugate or its symmetric image
                let image = S::Symmetry::image(&conjugate);
                let centre = if (points[i] - conjugate).norm() <= (points[i] - image).norm() {
                    conjugate
                } else {
                    image
                };
                let box_of_conjugate = Certificate {
                    centre,
                    radii: c.radii,
                    real: false,
                    multiplicity: c.multiplicity,
                };
                if box_of_conjugate.contains(&points[i]) && c.multiplicity == multiplicities[i] {
                    Certification::Certified(box_of_conjugate)
                } else {
                    certify_end(system, &points[i], multiplicities[i], p, real_parameters)
                }
            }
            Certification::NotCertified(_) => certify_end(system, &points[i], multiplicities[i], p, real_parameters),
        };
    }
    // the symmetry changes signs of coordinates: the image of a box has the same radii
    let boxes: Vec<Option<CentreImageRadii<N>>> = certifications
        .iter()
        .map(|c| {
            c.certificate()
                .map(|c| (c.centre, S::Symmetry::image(&c.centre), c.radii))
        })
        .collect();
    let mut overlapping = Vec::new();
    for i in 0..boxes.len() {
        let Some((a, _, ra)) = &boxes[i] else { continue };
        for j in i + 1..boxes.len() {
            let Some((b, b_image, rb)) = &boxes[j] else { continue };
            if !disjoint(a, ra, b, rb) || !disjoint(a, ra, b_image, rb) {
                overlapping.push((i, j));
            }
        }
    }
    SetCertification {
        certifications,
        overlapping,
    }
}
