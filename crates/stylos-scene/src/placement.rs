//! Cameras for a scene that has none: N views on a ring or spread over a sphere around its bounding
//! sphere, all looking at the centre, far enough away that the bounding sphere fills the view.
use stylos_splat::bounds::SceneBounds;
use stylos_splat::camera::{Camera, Intrinsics, orbit_with_up};
use stylos_splat::vec3::{Vec3, cross, normalize};

use crate::{Result, SceneError};

/// Size, field of view and the world's up direction of the views to place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewSpec {
    pub width: u32,
    pub height: u32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// The scene's up direction: +y for glTF, −y for OpenCV-style (COLMAP, 3DGS) scenes.
    pub up: Vec3,
}

impl ViewSpec {
    pub fn intrinsics(&self) -> Result<Intrinsics> {
        if self.width == 0
            || self.height == 0
            || !(self.fov_y > 0.0 && self.fov_y < std::f32::consts::PI)
        {
            return Err(SceneError::Input(format!(
                "views of {}×{} with a {}° field of view",
                self.width,
                self.height,
                self.fov_y.to_degrees()
            )));
        }
        Ok(Intrinsics::from_fov(self.width, self.height, self.fov_y))
    }
}

/// `n` views on a ring `elevation` radians above the plane through the centre, evenly spaced.
pub fn ring(
    bounds: &SceneBounds,
    n: usize,
    spec: &ViewSpec,
    elevation: f32,
) -> Result<Vec<Camera>> {
    let k = spec.intrinsics()?;
    Ok(orbit_with_up(
        bounds.center,
        bounds.orbit_distance(&k),
        elevation,
        n,
        k,
        spec.up,
    )?)
}

/// `n` views spread evenly over a sphere (a Fibonacci lattice), with elevations kept within
/// ±`max_elevation` so that no view looks straight along the up direction.
pub fn sphere(
    bounds: &SceneBounds,
    n: usize,
    spec: &ViewSpec,
    max_elevation: f32,
) -> Result<Vec<Camera>> {
    let k = spec.intrinsics()?;
    let radius = bounds.orbit_distance(&k);
    let u = normalize(spec.up).ok_or_else(|| SceneError::Input("zero up vector".into()))?;
    let b1 = normalize(cross([1.0, 0.0, 0.0], u))
        .or_else(|| normalize(cross(u, [0.0, 0.0, 1.0])))
        .ok_or_else(|| SceneError::Input("zero up vector".into()))?;
    let b2 = cross(u, b1);
    let limit = max_elevation.clamp(0.0, 85f32.to_radians());
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    (0..n)
        .map(|i| {
            let h = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
            let el = h.asin().clamp(-limit, limit);
            let az = golden * i as f32;
            let dir: Vec3 = [0, 1, 2]
                .map(|a| el.cos() * (az.cos() * b1[a] + az.sin() * b2[a]) + el.sin() * u[a]);
            let eye = [0, 1, 2].map(|a| bounds.center[a] + radius * dir[a]);
            Ok(Camera::look_at(k, eye, bounds.center, u)?)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds() -> SceneBounds {
        SceneBounds::of_points(&[[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]], 0.0).unwrap()
    }

    fn spec() -> ViewSpec {
        ViewSpec {
            width: 64,
            height: 48,
            fov_y: 50f32.to_radians(),
            up: [0.0, 1.0, 0.0],
        }
    }

    #[test]
    fn views_look_at_the_centre_from_outside_the_bounds() {
        let b = bounds();
        for cams in [
            ring(&b, 6, &spec(), 0.3).unwrap(),
            sphere(&b, 11, &spec(), 60f32.to_radians()).unwrap(),
        ] {
            assert!(!cams.is_empty());
            for c in &cams {
                let p = c.project(b.center).unwrap();
                assert!(
                    (p[0] - 32.0).abs() < 1e-3 && (p[1] - 24.0).abs() < 1e-3,
                    "{p:?}"
                );
                let e = c.center();
                let d = ((0..3).map(|a| (e[a] - b.center[a]).powi(2)).sum::<f32>()).sqrt();
                assert!(d > b.radius, "camera inside the bounds");
            }
        }
        // The sphere's views differ in elevation, within the limit.
        let cams = sphere(&b, 9, &spec(), 40f32.to_radians()).unwrap();
        let heights: Vec<f32> = cams.iter().map(|c| c.center()[1] - b.center[1]).collect();
        let r = b.orbit_distance(&spec().intrinsics().unwrap());
        assert!(
            heights
                .iter()
                .all(|h| h.abs() <= r * 40f32.to_radians().sin() + 1e-3)
        );
        assert!(heights.iter().any(|&h| h > 0.1) && heights.iter().any(|&h| h < -0.1));
    }

    #[test]
    fn bad_specs_are_errors() {
        let mut s = spec();
        s.fov_y = 0.0;
        assert!(ring(&bounds(), 4, &s, 0.0).is_err());
        let mut s = spec();
        s.up = [0.0; 3];
        assert!(sphere(&bounds(), 4, &s, 0.5).is_err());
        assert!(ring(&bounds(), 4, &spec(), 2.0).is_err());
    }
}
