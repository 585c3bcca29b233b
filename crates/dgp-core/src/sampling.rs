//! Random robots drawn as in thesis section 5.2.
//!
//! Base anchors uniform in cubes of side 4 centred on the vertices of a horizontal regular
//! hexagon of circumradius 10 (a vertex on the x axis); platform anchors uniform in cubes of
//! side 1 centred on a hexagon of circumradius 3.5, whose plane lies 1.5 from G along the
//! load (z along the load: b_z close to +1.5, as in the thesis' Tables 5.2-5.4); cable
//! lengths uniform in [10, 16]; load [0, 0, 10].

use crate::robot::Robot;
use rand::Rng;

#[derive(Clone, Debug, PartialEq)]
pub struct HexagonSampler {
    pub base_radius: f64,
    pub base_cube: f64,
    pub platform_radius: f64,
    pub platform_cube: f64,
    /// Offset of the platform hexagon's plane from G along the load.
    pub platform_offset: f64,
    pub min_length: f64,
    pub max_length: f64,
    pub load: f64,
}

impl Default for HexagonSampler {
    fn default() -> Self {
        HexagonSampler {
            base_radius: 10.0,
            base_cube: 4.0,
            platform_radius: 3.5,
            platform_cube: 1.0,
            platform_offset: 1.5,
            min_length: 10.0,
            max_length: 16.0,
            load: 10.0,
        }
    }
}

fn vertex(radius: f64, i: usize, z: f64) -> [f64; 3] {
    let angle = i as f64 * std::f64::consts::FRAC_PI_3;
    [radius * angle.cos(), radius * angle.sin(), z]
}

impl HexagonSampler {
    /// The centre of the distribution: every anchor at its cube's centre, every cable of
    /// the mean length. Its family starts (`taut::family_starts`) serve every sample.
    pub fn centre(&self) -> Robot {
        Robot {
            a: (0..6).map(|i| vertex(self.base_radius, i, 0.0)).collect(),
            b: (0..6)
                .map(|i| vertex(self.platform_radius, i, self.platform_offset))
                .collect(),
            g: [0.0; 3],
            load: [0.0, 0.0, self.load],
            lengths: vec![0.5 * (self.min_length + self.max_length); 6],
        }
    }

    /// A 6-cable robot; anchor i sits near hexagon vertex i.
    pub fn sample<R: Rng>(&self, rng: &mut R) -> Robot {
        let mut cube = |centre: [f64; 3], side: f64| -> [f64; 3] {
            std::array::from_fn(|k| centre[k] + side * (rng.gen::<f64>() - 0.5))
        };
        let a = (0..6)
            .map(|i| cube(vertex(self.base_radius, i, 0.0), self.base_cube))
            .collect();
        let b = (0..6)
            .map(|i| {
                cube(
                    vertex(self.platform_radius, i, self.platform_offset),
                    self.platform_cube,
                )
            })
            .collect();
        let lengths = (0..6)
            .map(|_| rng.gen_range(self.min_length..self.max_length))
            .collect();
        Robot {
            a,
            b,
            g: [0.0; 3],
            load: [0.0, 0.0, self.load],
            lengths,
        }
    }
}

impl Robot {
    /// The robot made of the cables of `group` only (0-based indices).
    pub fn sub_robot(&self, group: &[usize]) -> Robot {
        Robot {
            a: group.iter().map(|&i| self.a[i]).collect(),
            b: group.iter().map(|&i| self.b[i]).collect(),
            g: self.g,
            load: self.load,
            lengths: group.iter().map(|&i| self.lengths[i]).collect(),
        }
    }
}
