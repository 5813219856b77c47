//! Cameras for the orbit render: a full ring when the content views surround the scene, otherwise a
//! sweep back and forth over the azimuths the content views cover (a room seen from one side is
//! not shown from behind its walls).
use anyhow::{Context, Result};
use stylos::splat::bounds::SceneBounds;
use stylos::splat::camera::{Camera, Intrinsics};
use stylos::splat::scene::GaussianScene;
use stylos::splat::vec3::{cross, dot, normalize, sub};

pub fn cameras(
    scene: &GaussianScene,
    content: &[Camera],
    frames: usize,
    (w, h): (u32, u32),
    up: [f32; 3],
) -> Result<Vec<Camera>> {
    let bounds =
        SceneBounds::of_points(&scene.means, 0.02).context("the stylized scene is empty")?;
    let c = bounds.center;
    let k = Intrinsics::from_fov(w, h, 45f32.to_radians());
    // Azimuth, elevation and distance of each content camera around the centre, in a basis with
    // `up` as the vertical.
    let u = normalize(up).context("the scene's up direction is zero")?;
    let b1 = normalize(if u[0].abs() < 0.9 {
        cross([1.0, 0.0, 0.0], u)
    } else {
        cross(u, [0.0, 0.0, 1.0])
    })
    .context("degenerate orbit basis")?;
    let b2 = cross(u, b1);
    let polar: Vec<(f32, f32, f32)> = content
        .iter()
        .map(|cam| {
            let d = sub(cam.center(), c);
            let r = dot(d, d).sqrt();
            let az = dot(d, b2).atan2(dot(d, b1));
            (az, (dot(d, u) / r).asin(), r)
        })
        .collect();
    let (elev, dist) = if polar.is_empty() {
        (25f32.to_radians(), bounds.orbit_distance(&k))
    } else {
        let n = polar.len() as f32;
        (
            polar.iter().map(|p| p.1).sum::<f32>() / n,
            polar.iter().map(|p| p.2).sum::<f32>() / n,
        )
    };
    // The largest gap between sorted azimuths: a small covered arc means a sweep.
    let mut az: Vec<f32> = polar.iter().map(|p| p.0).collect();
    az.sort_by(f32::total_cmp);
    let (start, span) = if az.len() < 2 {
        (0.0, std::f32::consts::TAU)
    } else {
        let tau = std::f32::consts::TAU;
        let (gap, i) = (0..az.len())
            .map(|i| ((az[(i + 1) % az.len()] - az[i]).rem_euclid(tau), i))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        let start = az[(i + 1) % az.len()];
        if gap > 1.2 {
            (start, tau - gap)
        } else {
            (0.0, tau)
        }
    };
    let full = span >= std::f32::consts::TAU - 1e-3;
    (0..frames)
        .map(|f| {
            let t = f as f32 / frames.max(1) as f32;
            let a = if full {
                start + span * t
            } else {
                // Ping-pong: out and back along the arc.
                start + span * (1.0 - (2.0 * t - 1.0).abs())
            };
            let dir = [0, 1, 2]
                .map(|i| elev.cos() * (a.cos() * b1[i] + a.sin() * b2[i]) + elev.sin() * u[i]);
            let eye = [0, 1, 2].map(|i| c[i] + dist * dir[i]);
            Ok(Camera::look_at(k, eye, c, up)?)
        })
        .collect()
}
