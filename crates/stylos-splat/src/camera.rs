//! Pinhole cameras in the **OpenCV convention** (the Stylos network's and gsplat's): camera axes x
//! right, y down, z forward; a point is in front of the camera when its camera-space z > 0.
//!
//! Matrices are plain arrays, **row-major** (`m[row][col]`), acting on column vectors (`p' = M·p`),
//! so a rigid 4×4 is `[[R, t], [0, 0, 0, 1]]` with the translation in the last column. glTF JSON
//! stores matrices column-major: use [`mat4_from_column_major`] on its 16 numbers.
//!
//! Pixel coordinates are continuous: pixel (i, j) covers [i, i+1) × [j, j+1), so its centre is at
//! +0.5 and a principal point of (W/2, H/2) is the image centre.

use thiserror::Error;

pub use crate::vec3::Vec3;
use crate::vec3::{add, cross, dot, neg, normalize, sub};

/// Row-major 3×3.
pub type Mat3 = [[f32; 3]; 3];
/// Row-major 4×4 acting on column vectors.
pub type Mat4 = [[f32; 4]; 4];

/// The world "up" of the OpenCV-style world the network predicts (first camera ≈ identity): −y.
pub const OPENCV_UP: Vec3 = [0.0, -1.0, 0.0];

#[derive(Debug, Error, PartialEq)]
pub enum CameraError {
    #[error("degenerate camera: {0}")]
    Degenerate(&'static str),
    #[error("camera-to-world matrix is not a rotation plus translation: {0}")]
    NotRigid(&'static str),
}

/// Pinhole intrinsics in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    pub width: u32,
    pub height: u32,
}

impl Intrinsics {
    /// Square pixels, principal point at the image centre, vertical field of view `fov_y` in
    /// radians (glTF's `yfov`).
    pub fn from_fov(width: u32, height: u32, fov_y: f32) -> Self {
        let f = 0.5 * height as f32 / (0.5 * fov_y).tan();
        Self {
            fx: f,
            fy: f,
            cx: 0.5 * width as f32,
            cy: 0.5 * height as f32,
            width,
            height,
        }
    }

    /// Horizontal field of view in radians.
    pub fn fov_x(&self) -> f32 {
        2.0 * (0.5 * self.width as f32 / self.fx).atan()
    }

    /// Vertical field of view in radians.
    pub fn fov_y(&self) -> f32 {
        2.0 * (0.5 * self.height as f32 / self.fy).atan()
    }

    /// The 3×3 matrix K.
    pub fn matrix(&self) -> Mat3 {
        [
            [self.fx, 0.0, self.cx],
            [0.0, self.fy, self.cy],
            [0.0, 0.0, 1.0],
        ]
    }

    /// `[fx/W, fy/H, cx/W, cy/H]`, the normalised form the Stylos network returns.
    pub fn normalized(&self) -> [f32; 4] {
        let (w, h) = (self.width as f32, self.height as f32);
        [self.fx / w, self.fy / h, self.cx / w, self.cy / h]
    }

    /// Inverse of [`Intrinsics::normalized`] for an image of `width × height`.
    pub fn from_normalized(n: [f32; 4], width: u32, height: u32) -> Self {
        let (w, h) = (width as f32, height as f32);
        Self {
            fx: n[0] * w,
            fy: n[1] * h,
            cx: n[2] * w,
            cy: n[3] * h,
            width,
            height,
        }
    }
}

/// A pinhole camera: intrinsics and a rigid world-to-camera transform (OpenCV axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub intrinsics: Intrinsics,
    /// World-to-camera `[[R, t], [0, 0, 0, 1]]`, row-major; must be rigid.
    pub world_to_camera: Mat4,
}

impl Camera {
    /// From a world-to-camera rotation (rows: camera x, y, z axes in world coordinates) and
    /// translation.
    pub fn from_rotation_translation(intrinsics: Intrinsics, r: Mat3, t: Vec3) -> Self {
        Self {
            intrinsics,
            world_to_camera: rigid(r, t),
        }
    }

    /// A camera at `eye` looking at `target`, with `up` (world direction) pointing up on screen,
    /// i.e. towards −y of the camera. Fails when `eye == target` or `up` is parallel to the view.
    pub fn look_at(
        intrinsics: Intrinsics,
        eye: Vec3,
        target: Vec3,
        up: Vec3,
    ) -> Result<Self, CameraError> {
        let z = normalize(sub(target, eye))
            .ok_or(CameraError::Degenerate("eye and target coincide"))?;
        let up = normalize(up).ok_or(CameraError::Degenerate("zero up vector"))?;
        // Camera y points down, so x = y × z = (−up) × z = z × up.
        let x = normalize(cross(z, up)).ok_or(CameraError::Degenerate(
            "up is parallel to the view direction",
        ))?;
        let y = cross(z, x);
        let r = [x, y, z];
        Ok(Self::from_rotation_translation(
            intrinsics,
            r,
            neg(mat3_vec(&r, eye)),
        ))
    }

    /// From a camera-to-world matrix in OpenCV axes. Scale in the upper 3×3 (as glTF node
    /// transforms may carry) is removed; shear, reflection or a projective last row are errors.
    pub fn from_camera_to_world(intrinsics: Intrinsics, c2w: Mat4) -> Result<Self, CameraError> {
        if c2w.iter().flatten().any(|v| !v.is_finite()) {
            return Err(CameraError::NotRigid("non-finite entries"));
        }
        if c2w[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(CameraError::NotRigid("last row is not 0 0 0 1"));
        }
        // Columns are the camera axes in world coordinates.
        let mut axes = [[0.0f32; 3]; 3];
        for (c, axis) in axes.iter_mut().enumerate() {
            *axis = normalize([c2w[0][c], c2w[1][c], c2w[2][c]])
                .ok_or(CameraError::NotRigid("zero axis"))?;
        }
        let ortho = [(0, 1), (0, 2), (1, 2)]
            .iter()
            .all(|&(a, b)| dot(axes[a], axes[b]).abs() < 1e-3);
        if !ortho {
            return Err(CameraError::NotRigid("axes are not orthogonal"));
        }
        if dot(cross(axes[0], axes[1]), axes[2]) < 0.0 {
            return Err(CameraError::NotRigid("axes are left-handed (a reflection)"));
        }
        let eye = [c2w[0][3], c2w[1][3], c2w[2][3]];
        // R (world-to-camera) has the camera axes as rows.
        Ok(Self::from_rotation_translation(
            intrinsics,
            axes,
            neg(mat3_vec(&axes, eye)),
        ))
    }

    /// From a glTF/OpenGL camera-to-world matrix (a camera node's world transform; camera axes
    /// x right, y up, looking down −z).
    pub fn from_gltf(
        intrinsics: Intrinsics,
        gl_camera_to_world: Mat4,
    ) -> Result<Self, CameraError> {
        Self::from_camera_to_world(intrinsics, flip_yz(gl_camera_to_world))
    }

    /// The glTF/OpenGL camera-to-world matrix (y up, −z forward) of this camera.
    pub fn to_gltf(&self) -> Mat4 {
        flip_yz(self.camera_to_world())
    }

    /// World-to-camera rotation R.
    pub fn rotation(&self) -> Mat3 {
        let m = &self.world_to_camera;
        [0, 1, 2].map(|r| [m[r][0], m[r][1], m[r][2]])
    }

    /// World-to-camera translation t.
    pub fn translation(&self) -> Vec3 {
        let m = &self.world_to_camera;
        [m[0][3], m[1][3], m[2][3]]
    }

    /// Camera-to-world in OpenCV axes (the inverse rigid transform).
    pub fn camera_to_world(&self) -> Mat4 {
        let rt = transpose(self.rotation());
        rigid(rt, neg(mat3_vec(&rt, self.translation())))
    }

    /// The camera centre in world coordinates, `−Rᵀ·t`.
    pub fn center(&self) -> Vec3 {
        neg(mat3_vec(&transpose(self.rotation()), self.translation()))
    }

    /// The viewing direction (camera +z) in world coordinates.
    pub fn forward(&self) -> Vec3 {
        self.rotation()[2]
    }

    /// A world point in camera coordinates (z is the depth along the view).
    pub fn to_camera(&self, p: Vec3) -> Vec3 {
        add(mat3_vec(&self.rotation(), p), self.translation())
    }

    /// Pixel coordinates of a world point, `None` when it is not in front of the camera (z ≤ 0).
    pub fn project(&self, p: Vec3) -> Option<[f32; 2]> {
        let [x, y, z] = self.to_camera(p);
        if z <= 0.0 {
            return None;
        }
        let k = &self.intrinsics;
        Some([k.fx * x / z + k.cx, k.fy * y / z + k.cy])
    }
}

/// `n_frames` cameras on a circle around `center` at distance `radius`, all looking at `center`,
/// `elevation` radians above the horizontal plane, in a world whose up is −y (OpenCV, as the
/// network predicts). See [`orbit_with_up`].
pub fn orbit(
    center: Vec3,
    radius: f32,
    elevation: f32,
    n_frames: usize,
    intrinsics: Intrinsics,
) -> Result<Vec<Camera>, CameraError> {
    orbit_with_up(center, radius, elevation, n_frames, intrinsics, OPENCV_UP)
}

/// Orbit around `center` for a world whose up direction is `up` (+y for glTF scenes). Frame 0 sits
/// in direction `x × up` from the centre (−z for the OpenCV up, +z for glTF's), so it sees the
/// scene the way a default camera of that world does; azimuth then steps by 2π / `n_frames`.
/// `|elevation|` must be below π/2.
pub fn orbit_with_up(
    center: Vec3,
    radius: f32,
    elevation: f32,
    n_frames: usize,
    intrinsics: Intrinsics,
    up: Vec3,
) -> Result<Vec<Camera>, CameraError> {
    if radius <= 0.0 || !radius.is_finite() {
        return Err(CameraError::Degenerate("orbit radius must be positive"));
    }
    if elevation.is_nan() || elevation.abs() >= std::f32::consts::FRAC_PI_2 {
        return Err(CameraError::Degenerate(
            "orbit elevation must be within ±90°",
        ));
    }
    let u = normalize(up).ok_or(CameraError::Degenerate("zero up vector"))?;
    let b1 = normalize(cross([1.0, 0.0, 0.0], u))
        .or_else(|| normalize(cross(u, [0.0, 0.0, 1.0])))
        .ok_or(CameraError::Degenerate("zero up vector"))?;
    let b2 = cross(u, b1);
    (0..n_frames)
        .map(|i| {
            let az = std::f32::consts::TAU * i as f32 / n_frames as f32;
            let (ce, se) = (elevation.cos(), elevation.sin());
            let dir = [0, 1, 2].map(|k| ce * (az.cos() * b1[k] + az.sin() * b2[k]) + se * u[k]);
            let eye = add(center, dir.map(|d| d * radius));
            Camera::look_at(intrinsics, eye, center, u)
        })
        .collect()
}

/// A row-major matrix from glTF's column-major 16 numbers.
pub fn mat4_from_column_major(m: &[f32; 16]) -> Mat4 {
    [0, 1, 2, 3].map(|r| [0, 1, 2, 3].map(|c| m[c * 4 + r]))
}

/// Switches camera axes between OpenCV and OpenGL (negate the y and z columns); its own inverse.
fn flip_yz(mut m: Mat4) -> Mat4 {
    for row in m.iter_mut().take(3) {
        row[1] = -row[1];
        row[2] = -row[2];
    }
    m
}

fn rigid(r: Mat3, t: Vec3) -> Mat4 {
    [
        [r[0][0], r[0][1], r[0][2], t[0]],
        [r[1][0], r[1][1], r[1][2], t[1]],
        [r[2][0], r[2][1], r[2][2], t[2]],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn transpose(m: Mat3) -> Mat3 {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[c][r]))
}

fn mat3_vec(m: &Mat3, v: Vec3) -> Vec3 {
    m.map(|row| dot(row, v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vec3::length;

    const K: Intrinsics = Intrinsics {
        fx: 100.0,
        fy: 120.0,
        cx: 64.0,
        cy: 40.0,
        width: 128,
        height: 80,
    };

    fn close(a: &[f32], b: &[f32], tol: f32) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn opencv_axes_of_look_at() {
        let cam = Camera::look_at(K, [0.0; 3], [0.0, 0.0, 5.0], OPENCV_UP).unwrap();
        assert!(close(
            cam.rotation().as_flattened(),
            &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            1e-6
        ));
        // x right, y down, z forward.
        let right = cam.project([1.0, 0.0, 5.0]).unwrap();
        let down = cam.project([0.0, 1.0, 5.0]).unwrap();
        assert!(right[0] > K.cx && (right[1] - K.cy).abs() < 1e-4);
        assert!(down[1] > K.cy && (down[0] - K.cx).abs() < 1e-4);
        assert!(cam.project([0.0, 0.0, -1.0]).is_none(), "behind the camera");
    }

    #[test]
    fn target_is_in_front_and_projects_to_the_principal_point() {
        let (eye, target) = ([1.0, -2.0, 3.0], [4.0, 2.0, -1.0]);
        let cam = Camera::look_at(K, eye, target, [0.0, 1.0, 0.0]).unwrap();
        let p = cam.to_camera(target);
        assert!(p[2] > 0.0 && (p[2] - length(sub(target, eye))).abs() < 1e-4);
        assert!(close(&cam.project(target).unwrap(), &[K.cx, K.cy], 1e-3));
        assert!(close(&cam.center(), &eye, 1e-5));
        // World up (+y here) appears above the centre: smaller v.
        let above = cam.project([4.0, 3.0, -1.0]).unwrap();
        assert!(above[1] < K.cy);
    }

    #[test]
    fn gltf_conversion_round_trips() {
        let cam = Camera::look_at(K, [2.0, 1.0, -3.0], [0.5, 0.0, 1.0], [0.0, 1.0, 0.0]).unwrap();
        let gl = cam.to_gltf();
        let back = Camera::from_gltf(K, gl).unwrap();
        assert!(close(
            back.world_to_camera.as_flattened(),
            cam.world_to_camera.as_flattened(),
            1e-5
        ));
        // The glTF camera looks down its −z column, the OpenCV one down its +z column.
        let fwd = cam.forward();
        assert!(close(&[-gl[0][2], -gl[1][2], -gl[2][2]], &fwd, 1e-5));
        assert!(close(&[gl[0][3], gl[1][3], gl[2][3]], &cam.center(), 1e-5));
    }

    #[test]
    fn identity_gltf_node_looks_down_negative_z_with_y_up() {
        let mut id = [[0.0f32; 4]; 4];
        (0..4).for_each(|i| id[i][i] = 1.0);
        let cam = Camera::from_gltf(K, id).unwrap();
        let p = cam.to_camera([0.0, 0.0, -5.0]);
        assert!(close(&p, &[0.0, 0.0, 5.0], 1e-6));
        assert!(close(
            &cam.project([0.0, 0.0, -5.0]).unwrap(),
            &[K.cx, K.cy],
            1e-4
        ));
        assert!(
            cam.project([0.0, 1.0, -5.0]).unwrap()[1] < K.cy,
            "+y is up on screen"
        );
        // Uniform node scale is accepted; shear is not.
        let mut scaled = id;
        (0..3).for_each(|i| scaled[i][i] = 2.0);
        assert!(Camera::from_gltf(K, scaled).is_ok());
        let mut shear = id;
        shear[0][1] = 0.5;
        assert!(matches!(
            Camera::from_gltf(K, shear),
            Err(CameraError::NotRigid(_))
        ));
        // glTF JSON order is column-major: the translation is in elements 12..15.
        let mut cols = [0.0f32; 16];
        [0, 5, 10, 15].iter().for_each(|&i| cols[i] = 1.0);
        cols[12..15].copy_from_slice(&[1.0, 2.0, 3.0]);
        let m = mat4_from_column_major(&cols);
        assert_eq!([m[0][3], m[1][3], m[2][3]], [1.0, 2.0, 3.0]);
    }

    #[test]
    fn orbit_cameras_look_at_the_centre() {
        let center = [1.0, -0.5, 4.0];
        for up in [OPENCV_UP, [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            let cams = orbit_with_up(center, 3.0, 0.4, 12, K, up).unwrap();
            assert_eq!(cams.len(), 12);
            for cam in &cams {
                assert!(close(&cam.project(center).unwrap(), &[K.cx, K.cy], 1e-3));
                assert!((length(sub(cam.center(), center)) - 3.0).abs() < 1e-4);
                // Positive elevation: above the centre along `up`.
                assert!(dot(sub(cam.center(), center), up) > 0.0);
            }
        }
        // Frame 0 of the default orbit sits behind the centre along −z, like the first camera.
        let cams = orbit(center, 2.0, 0.0, 4, K).unwrap();
        assert!(close(&cams[0].center(), &[1.0, -0.5, 2.0], 1e-5));
        assert!(orbit(center, 0.0, 0.0, 4, K).is_err());
        assert!(orbit(center, 1.0, std::f32::consts::FRAC_PI_2, 4, K).is_err());
        assert!(orbit(center, 1.0, 0.0, 0, K).unwrap().is_empty());
    }

    #[test]
    fn look_at_rejects_degenerate_input() {
        assert!(Camera::look_at(K, [1.0; 3], [1.0; 3], OPENCV_UP).is_err());
        assert!(Camera::look_at(K, [0.0; 3], [0.0, 2.0, 0.0], OPENCV_UP).is_err());
    }

    #[test]
    fn intrinsics_from_fov_and_normalised() {
        let k = Intrinsics::from_fov(123, 82, 90f32.to_radians());
        assert!((k.fy - 41.0).abs() < 1e-4 && k.fx == k.fy);
        assert!((k.cx - 61.5).abs() < 1e-6 && (k.cy - 41.0).abs() < 1e-6);
        assert!((k.fov_y() - 90f32.to_radians()).abs() < 1e-5);
        assert_eq!(Intrinsics::from_normalized(K.normalized(), 128, 80), K);
    }
}
