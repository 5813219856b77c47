//! Maps the vertex element's properties onto the 3DGS attributes and turns each decoded row into
//! one activated Gaussian.

use super::header::{Element, Kind, Scalar};
use super::{NonFinitePolicy, PlyError};
use crate::scene::GaussianScene;

// Slots of one decoded row: x y z, f_dc_0..2, opacity, scale_0..2, rot_0..3, then f_rest_*.
const MEAN: usize = 0;
const DC: usize = 3;
const OPACITY: usize = 6;
const SCALE: usize = 7;
const ROT: usize = 10;
const REST: usize = 14;
/// `f_rest_*` properties of SH degree 3, the most this reader takes.
const MAX_REST: usize = 45;

const REQUIRED: [&str; REST] = [
    "x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2",
    "rot_0", "rot_1", "rot_2", "rot_3",
];

/// Where each vertex property goes.
pub(crate) struct VertexLayout {
    /// Per property in header order: its type and its slot (`None`: ignored, e.g. `nx`).
    pub fields: Vec<(Scalar, Option<usize>)>,
    /// Bytes per row in binary files.
    pub record_size: usize,
    /// Property name of each slot, for error messages.
    names: Vec<String>,
    degree: u32,
    /// `f_rest` coefficients per channel, `(degree + 1)² − 1`.
    rest: usize,
}

impl VertexLayout {
    pub fn new(element: &Element, file: &str) -> Result<Self, PlyError> {
        let mut fields = Vec::with_capacity(element.props.len());
        let mut rest_indices: Vec<usize> = Vec::new();
        let mut found = [false; REST];
        for p in &element.props {
            let Kind::Scalar(ty) = p.kind else {
                return Err(PlyError::ListInVertex {
                    file: file.into(),
                    name: p.name.clone(),
                });
            };
            let slot = if let Some(i) = REQUIRED.iter().position(|r| *r == p.name) {
                found[i] = true;
                Some(i)
            } else if let Some(j) = p
                .name
                .strip_prefix("f_rest_")
                .and_then(|j| j.parse::<usize>().ok())
            {
                // Degree 3 has 45 of them; a larger index is no SH band this reader knows.
                if j >= MAX_REST {
                    return Err(PlyError::ShRest {
                        file: file.into(),
                        message: format!(
                            "property {}: f_rest_ runs 0..{MAX_REST} (SH degree 3)",
                            p.name
                        ),
                    });
                }
                rest_indices.push(j);
                Some(REST + j)
            } else {
                None
            };
            fields.push((ty, slot));
        }
        let missing: Vec<&str> = REQUIRED
            .iter()
            .zip(found)
            .filter(|(_, f)| !f)
            .map(|(n, _)| *n)
            .collect();
        if !missing.is_empty() {
            return Err(PlyError::MissingProperties {
                file: file.into(),
                names: missing.join(", "),
            });
        }
        let count = rest_indices.len();
        rest_indices.sort_unstable();
        if let Some(w) = rest_indices.windows(2).find(|w| w[0] == w[1]) {
            return Err(PlyError::ShRest {
                file: file.into(),
                message: format!("f_rest_{} appears twice", w[0]),
            });
        }
        let degree = match count {
            0 => 0,
            9 => 1,
            24 => 2,
            45 => 3,
            _ => {
                return Err(PlyError::ShRest {
                    file: file.into(),
                    message: format!(
                        "{count} f_rest properties; expected 0, 9, 24 or 45 (SH degree 0 to 3)"
                    ),
                });
            }
        };
        rest_indices.sort_unstable();
        if let Some(gap) = (0..count).find(|&j| rest_indices[j] != j) {
            return Err(PlyError::ShRest {
                file: file.into(),
                message: format!(
                    "f_rest properties are not numbered 0..{count}: f_rest_{gap} is missing"
                ),
            });
        }
        let mut names: Vec<String> = REQUIRED.iter().map(|s| s.to_string()).collect();
        names.extend((0..count).map(|j| format!("f_rest_{j}")));
        Ok(Self {
            record_size: fields.iter().map(|(t, _)| t.size()).sum(),
            fields,
            names,
            degree,
            rest: count / 3,
        })
    }

    /// Values per decoded row.
    pub fn slots(&self) -> usize {
        REST + 3 * self.rest
    }
}

/// Collects activated Gaussians, applying the NaN/Inf policy and counting what it fixed up.
pub(crate) struct SceneBuilder<'a> {
    layout: &'a VertexLayout,
    file: &'a str,
    policy: NonFinitePolicy,
    scene: GaussianScene,
    dropped: u64,
    zero_quats: u64,
}

impl<'a> SceneBuilder<'a> {
    /// `capacity` must already be checked against the file size.
    pub fn new(
        layout: &'a VertexLayout,
        file: &'a str,
        policy: NonFinitePolicy,
        capacity: usize,
    ) -> Self {
        let k = layout.rest + 1;
        let scene = GaussianScene {
            means: Vec::with_capacity(capacity),
            scales: Vec::with_capacity(capacity),
            rotations: Vec::with_capacity(capacity),
            opacities: Vec::with_capacity(capacity),
            sh_degree: layout.degree,
            sh: Vec::with_capacity(capacity * k),
        };
        Self {
            layout,
            file,
            policy,
            scene,
            dropped: 0,
            zero_quats: 0,
        }
    }

    /// Adds vertex number `vertex` from its decoded slots (raw file values).
    pub fn push(&mut self, vertex: u64, v: &[f64]) -> Result<(), PlyError> {
        let scales = [0, 1, 2].map(|i| v[SCALE + i].exp() as f32);
        let opacity = (1.0 / (1.0 + (-v[OPACITY]).exp())) as f32;
        let problem = (0..v.len()).find_map(|s| {
            if !v[s].is_finite() {
                Some((s, "is not a finite number"))
            } else if (SCALE..ROT).contains(&s) && !scales[s - SCALE].is_finite() {
                Some((s, "is too large a log scale (exp overflows f32)"))
            } else if !(v[s] as f32).is_finite() && s != OPACITY && !(SCALE..ROT).contains(&s) {
                Some((s, "is beyond the f32 range"))
            } else {
                None
            }
        });
        if let Some((slot, problem)) = problem {
            if self.policy == NonFinitePolicy::Drop {
                self.dropped += 1;
                return Ok(());
            }
            return Err(PlyError::BadValue {
                file: self.file.into(),
                vertex,
                property: self.layout.names[slot].clone(),
                value: v[slot],
                problem,
            });
        }
        let (rotation, zero) = normalize_quat([v[ROT], v[ROT + 1], v[ROT + 2], v[ROT + 3]]);
        self.zero_quats += zero as u64;
        let s = &mut self.scene;
        s.means.push([0, 1, 2].map(|i| v[MEAN + i] as f32));
        s.scales.push(scales);
        s.rotations.push(rotation);
        s.opacities.push(opacity);
        s.sh.push([0, 1, 2].map(|c| v[DC + c] as f32));
        let k = self.layout.rest;
        for j in 0..k {
            // f_rest is channel-major: channel c, coefficient j at c·K + j.
            s.sh.push([0, 1, 2].map(|c| v[REST + c * k + j] as f32));
        }
        Ok(())
    }

    pub fn finish(self) -> GaussianScene {
        if self.dropped > 0 {
            log::warn!(
                "{}: dropped {} Gaussians with NaN, infinite or out-of-range values",
                self.file,
                self.dropped
            );
        }
        if self.zero_quats > 0 {
            log::warn!(
                "{}: {} Gaussians have a zero rotation quaternion; read as the identity",
                self.file,
                self.zero_quats
            );
        }
        self.scene
    }
}

/// Normalises a w,x,y,z quaternion in f64. A zero quaternion becomes the identity (the reference
/// 3DGS rotation formula also yields the identity matrix for it); the flag says so.
pub(crate) fn normalize_quat(q: [f64; 4]) -> ([f32; 4], bool) {
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    if norm == 0.0 || !norm.is_finite() {
        return ([1.0, 0.0, 0.0, 0.0], true);
    }
    (q.map(|c| (c / norm) as f32), false)
}
