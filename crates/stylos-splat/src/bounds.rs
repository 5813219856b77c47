//! Robust bounds of a scene's centres, to aim cameras and orbits at it. Fused scenes carry a few
//! far-away floaters, so the box spans per-axis percentiles rather than the extremes.

use crate::camera::Intrinsics;
use crate::scene::GaussianScene;
use crate::vec3::{Vec3, length, sub};

/// Lower percentile (and `1 −` it the upper) used by [`SceneBounds::of_scene`].
pub const DEFAULT_PERCENTILE: f32 = 0.02;

/// An axis-aligned box of the bulk of a scene, its centre and the radius of its bounding sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneBounds {
    pub min: Vec3,
    pub max: Vec3,
    pub center: Vec3,
    /// Half the box diagonal.
    pub radius: f32,
}

impl SceneBounds {
    /// The 2nd to 98th percentile box of the Gaussian centres; `None` for an empty scene.
    pub fn of_scene(scene: &GaussianScene) -> Option<Self> {
        Self::of_points(&scene.means, DEFAULT_PERCENTILE)
    }

    /// The box from the `p`-th to the `(1 − p)`-th percentile on each axis (`p` in [0, 0.5];
    /// 0 gives the exact extremes). Non-finite points are ignored; `None` when none is left.
    pub fn of_points(points: &[Vec3], p: f32) -> Option<Self> {
        let p = p.clamp(0.0, 0.5);
        let mut min = [0.0; 3];
        let mut max = [0.0; 3];
        let mut axis: Vec<f32> = Vec::with_capacity(points.len());
        for a in 0..3 {
            axis.clear();
            axis.extend(
                points
                    .iter()
                    .filter(|q| q.iter().all(|v| v.is_finite()))
                    .map(|q| q[a]),
            );
            if axis.is_empty() {
                return None;
            }
            let last = axis.len() - 1;
            let lo = (p * last as f32).round() as usize;
            let hi = last - lo;
            min[a] = *axis.select_nth_unstable_by(lo, f32::total_cmp).1;
            max[a] = *axis.select_nth_unstable_by(hi, f32::total_cmp).1;
        }
        let center = [0, 1, 2].map(|a| 0.5 * (min[a] + max[a]));
        Some(Self {
            min,
            max,
            center,
            radius: 0.5 * length(sub(max, min)),
        })
    }

    /// Camera distance from the centre at which the bounding sphere fills the narrower field of
    /// view of `intrinsics` (for [`crate::camera::orbit`]); positive even for a one-point scene.
    pub fn orbit_distance(&self, intrinsics: &Intrinsics) -> f32 {
        let half = 0.5 * intrinsics.fov_x().min(intrinsics.fov_y());
        self.radius.max(1e-6) / half.sin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_bounds_ignore_outliers() {
        // A 10×10×10 grid in [0, 9]³ plus two far floaters.
        let mut pts: Vec<Vec3> = (0..1000)
            .map(|i| [(i % 10) as f32, ((i / 10) % 10) as f32, (i / 100) as f32])
            .collect();
        pts.push([1e6, -1e6, 1e6]);
        pts.push([f32::NAN, 0.0, 0.0]);
        let b = SceneBounds::of_points(&pts, 0.02).unwrap();
        for a in 0..3 {
            assert!(b.min[a] >= 0.0 && b.min[a] <= 1.0, "{b:?}");
            assert!(b.max[a] >= 8.0 && b.max[a] <= 9.0, "{b:?}");
        }
        let exact = SceneBounds::of_points(&pts[..1000], 0.0).unwrap();
        assert_eq!(
            (exact.min, exact.max, exact.center),
            ([0.0; 3], [9.0; 3], [4.5; 3])
        );
        assert!((exact.radius - 4.5 * 3f32.sqrt()).abs() < 1e-5);
        assert!(SceneBounds::of_points(&[], 0.02).is_none());
        let one = SceneBounds::of_points(&[[1.0, 2.0, 3.0]], 0.02).unwrap();
        assert_eq!((one.center, one.radius), ([1.0, 2.0, 3.0], 0.0));
        let k = Intrinsics::from_fov(64, 64, 90f32.to_radians());
        assert!(one.orbit_distance(&k) > 0.0);
        assert!((exact.orbit_distance(&k) - exact.radius * 2f32.sqrt()).abs() < 1e-3);
    }
}
