//! The 3D view's camera: orbits a target point on a sphere around it, with the scene's up direction
//! kept vertical. Left drag orbits, right or middle drag pans, the wheel zooms.
use stylos::splat::bounds::SceneBounds;
use stylos::splat::camera::{Camera, CameraError, Intrinsics};
use stylos::splat::vec3::{Vec3, cross, dot, normalize, sub};

/// Radians of orbit per dragged point.
const ORBIT_PER_POINT: f32 = 0.008;
/// Pitch stays short of the poles, where the up direction would be parallel to the view.
const MAX_PITCH: f32 = 1.5;
/// Vertical field of view of the 3D view.
pub const FOV_Y: f32 = 45.0 * std::f32::consts::PI / 180.0;

/// Where the camera is, as angles around a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub target: Vec3,
    pub distance: f32,
    /// Azimuth around `up`, radians.
    pub yaw: f32,
    /// Elevation above the plane normal to `up`, radians.
    pub pitch: f32,
}

/// An orbit camera with a home pose (what "reset view" returns to).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub pose: Pose,
    pub home: Pose,
    up: Vec3,
    /// Two unit vectors spanning the plane normal to `up` (azimuth 0 and 90°).
    basis: [Vec3; 2],
}

impl OrbitCamera {
    /// A camera that frames `bounds` from `yaw`, `pitch` (radians), with `up` as the vertical.
    pub fn framing(bounds: &SceneBounds, up: Vec3, yaw: f32, pitch: f32) -> Option<Self> {
        let up = normalize(up)?;
        let b1 = normalize(if up[0].abs() < 0.9 {
            cross([1.0, 0.0, 0.0], up)
        } else {
            cross(up, [0.0, 0.0, 1.0])
        })?;
        let basis = [b1, cross(up, b1)];
        // The narrower field of view of a square view; wider windows only show more around it.
        let k = Intrinsics::from_fov(512, 512, FOV_Y);
        let pose = Pose {
            target: bounds.center,
            distance: bounds.orbit_distance(&k),
            yaw,
            pitch: pitch.clamp(-MAX_PITCH, MAX_PITCH),
        };
        Some(Self {
            pose,
            home: pose,
            up,
            basis,
        })
    }

    /// Frames `bounds` from where `camera` looks (its azimuth and elevation around the centre).
    pub fn framing_from(bounds: &SceneBounds, up: Vec3, camera: &Camera) -> Option<Self> {
        let mut c = Self::framing(bounds, up, 0.0, 0.4)?;
        let d = sub(camera.center(), bounds.center);
        let r = dot(d, d).sqrt();
        if r > 0.0 && r.is_finite() {
            c.pose.yaw = dot(d, c.basis[1]).atan2(dot(d, c.basis[0]));
            c.pose.pitch = (dot(d, c.up) / r).clamp(-1.0, 1.0).asin();
            c.pose.pitch = c.pose.pitch.clamp(-MAX_PITCH, MAX_PITCH);
            c.home = c.pose;
        }
        Some(c)
    }

    /// The scene's up direction.
    pub fn up(&self) -> Vec3 {
        self.up
    }

    /// Orbits by a drag of `dx`, `dy` points (right drags turn the scene right, down drags tilt
    /// the camera up over it).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.pose.yaw -= dx * ORBIT_PER_POINT;
        self.pose.pitch = (self.pose.pitch + dy * ORBIT_PER_POINT).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves the target with the cursor: a drag of `dx`, `dy` points in a view `view_height`
    /// points tall moves the point under the cursor by the same amount on screen.
    pub fn pan(&mut self, dx: f32, dy: f32, view_height: f32) {
        let Ok(cam) = self.camera(64, 64) else {
            return;
        };
        let r = cam.rotation();
        let world_per_point = 2.0 * self.pose.distance * (FOV_Y / 2.0).tan() / view_height.max(1.0);
        // Camera x is right and y is down on screen.
        for (i, t) in self.pose.target.iter_mut().enumerate() {
            *t -= world_per_point * (dx * r[0][i] + dy * r[1][i]);
        }
    }

    /// Zooms by a wheel movement of `scroll` points (positive: closer).
    pub fn zoom(&mut self, scroll: f32) {
        let d = self.pose.distance * (-scroll * 0.002).exp();
        let min = self.home.distance * 1e-3;
        let max = self.home.distance * 1e3;
        self.pose.distance = d.clamp(min, max);
    }

    /// Back to the home pose.
    pub fn reset(&mut self) {
        self.pose = self.home;
    }

    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        let Pose {
            target,
            distance,
            yaw,
            pitch,
        } = self.pose;
        let [b1, b2] = self.basis;
        let dir = [0, 1, 2].map(|i| {
            pitch.cos() * (yaw.cos() * b1[i] + yaw.sin() * b2[i]) + pitch.sin() * self.up[i]
        });
        [0, 1, 2].map(|i| target[i] + distance * dir[i])
    }

    /// The camera for a view of `width × height` pixels.
    pub fn camera(&self, width: u32, height: u32) -> Result<Camera, CameraError> {
        let k = Intrinsics::from_fov(width, height, FOV_Y);
        Camera::look_at(k, self.eye(), self.pose.target, self.up)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds() -> SceneBounds {
        SceneBounds::of_points(&[[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]], 0.0).unwrap()
    }

    #[test]
    fn the_target_projects_to_the_centre_from_any_pose() {
        for up in [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]] {
            let mut c = OrbitCamera::framing(&bounds(), up, 0.3, 0.2).unwrap();
            for (dx, dy) in [(0.0, 0.0), (120.0, -40.0), (-300.0, 500.0)] {
                c.orbit(dx, dy);
                let cam = c.camera(200, 100).unwrap();
                let p = cam.project(c.pose.target).unwrap();
                assert!(
                    (p[0] - 100.0).abs() < 1e-3 && (p[1] - 50.0).abs() < 1e-3,
                    "{p:?}"
                );
                assert!(c.pose.pitch.abs() <= MAX_PITCH);
            }
        }
    }

    #[test]
    fn up_stays_up_on_screen() {
        let c = OrbitCamera::framing(&bounds(), [0.0, 1.0, 0.0], 1.0, 0.3).unwrap();
        let cam = c.camera(100, 100).unwrap();
        let above = [0.0, 0.5, 0.0];
        let (a, o) = (cam.project(above).unwrap(), cam.project([0.0; 3]).unwrap());
        assert!(
            a[1] < o[1],
            "a point above the target must be higher on screen"
        );
    }

    #[test]
    fn pan_moves_the_target_with_the_cursor() {
        let mut c = OrbitCamera::framing(&bounds(), [0.0, 1.0, 0.0], 0.0, 0.0).unwrap();
        let before = c.camera(100, 100).unwrap();
        let start = c.pose.target;
        c.pan(10.0, 0.0, 100.0);
        // The old target now appears 10 px to the right of the centre.
        let p = before.project(start).unwrap();
        let cam = c.camera(100, 100).unwrap();
        let q = cam.project(start).unwrap();
        assert!((p[0] - 50.0).abs() < 1e-3);
        assert!((q[0] - 60.0).abs() < 0.05, "{q:?}");
    }

    #[test]
    fn zoom_and_reset() {
        let mut c = OrbitCamera::framing(&bounds(), [0.0, 1.0, 0.0], 0.0, 0.0).unwrap();
        let d = c.pose.distance;
        c.zoom(100.0);
        assert!(c.pose.distance < d);
        c.zoom(-1e9);
        assert!(c.pose.distance <= d * 1e3 + 1e-3);
        c.orbit(50.0, 50.0);
        c.reset();
        assert_eq!(c.pose, c.home);
    }

    #[test]
    fn framing_from_a_camera_keeps_its_direction() {
        let b = bounds();
        let k = Intrinsics::from_fov(64, 64, FOV_Y);
        let eye = [3.0, 2.0, -4.0];
        let cam = Camera::look_at(k, eye, b.center, [0.0, 1.0, 0.0]).unwrap();
        let c = OrbitCamera::framing_from(&b, [0.0, 1.0, 0.0], &cam).unwrap();
        let e = c.eye();
        let dir = normalize(sub(e, b.center)).unwrap();
        let want = normalize(sub(eye, b.center)).unwrap();
        assert!(dot(dir, want) > 0.9999, "{dir:?} vs {want:?}");
    }
}
