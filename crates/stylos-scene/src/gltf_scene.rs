//! glTF 2.0 scenes (`.gltf` with external or embedded buffers, and `.glb`) flattened into world-space
//! triangles grouped by material, ready to render as content views.
//!
//! Read: the default scene's node hierarchy and transforms, triangle meshes (indexed or not), base
//! colour factors and textures with their samplers and texture coordinates, vertex colours, alpha
//! modes (opaque, mask; blend is drawn as opaque) and perspective cameras. Hostile input is refused
//! with the file and the problem named: external URIs must be relative paths inside the model's
//! folder (no `..`, no absolute paths, no schemes); every accessor is bounds-checked against its
//! buffer before it is read; indices must address existing vertices; scenes over [`MAX_TRIANGLES`]
//! are refused.
use std::borrow::Cow;
use std::path::{Component, Path, PathBuf};

use base64::Engine;
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;

use stylos_splat::camera::{Camera, Intrinsics};

use crate::{Result, SceneError};

/// Triangles a scene may have in all (after instancing).
pub const MAX_TRIANGLES: usize = 4 << 20;
/// Texture pixels a scene may have in all.
pub const MAX_TEXTURE_PIXELS: u64 = 1 << 27;
/// Node instances (a node reached through several parents counts each time) a scene may draw.
pub const MAX_NODE_INSTANCES: usize = 1 << 20;
/// glTF, GLB and external buffer or image files larger than this are refused before reading.
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// How a texture is sampled (from the glTF sampler).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sampling {
    pub repeat_u: Wrap,
    pub repeat_v: Wrap,
    /// Nearest-neighbour magnification (glTF `NEAREST`), else linear.
    pub nearest: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    Mirror,
    Clamp,
}

/// An RGBA8 texture (sRGB-encoded, as glTF base colour textures are).
#[derive(Clone, Debug)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Alpha {
    Opaque,
    /// Fragments with alpha under the cutoff are discarded.
    Mask(f32),
}

#[derive(Clone, Debug)]
pub struct Material {
    /// Linear RGBA factor.
    pub base_color: [f32; 4],
    /// Texture index and sampling, with the texture-coordinate set it uses.
    pub texture: Option<(usize, Sampling)>,
    pub alpha: Alpha,
}

/// A vertex in world space.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Vertex {
    pub position: [f32; 3],
    pub uv: [f32; 2],
    /// Linear RGBA vertex colour (white without `COLOR_0`).
    pub color: [f32; 4],
}

/// Triangles (three vertices each) of one material.
#[derive(Clone, Debug)]
pub struct Draw {
    pub material: usize,
    pub vertices: Vec<Vertex>,
}

/// A camera found in the scene: its world transform (glTF: y up, −z forward) and lens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneCamera {
    /// Camera-to-world, row-major.
    pub camera_to_world: [[f32; 4]; 4],
    pub yfov: f32,
    pub aspect: Option<f32>,
    pub znear: f32,
}

/// A flattened glTF scene.
#[derive(Clone, Debug, Default)]
pub struct MeshScene {
    pub draws: Vec<Draw>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub cameras: Vec<SceneCamera>,
}

impl SceneCamera {
    /// This camera in the OpenCV convention for a `width × height` view: focal length from the
    /// vertical field of view, principal point at the centre, any scale in its transform removed.
    pub fn to_camera(&self, width: u32, height: u32) -> Result<Camera> {
        if !(self.yfov > 0.0 && self.yfov < std::f32::consts::PI) {
            return Err(SceneError::Input(format!(
                "a glTF camera with a vertical field of view of {} rad",
                self.yfov
            )));
        }
        let k = Intrinsics::from_fov(width, height, self.yfov);
        let mut m = self.camera_to_world;
        for c in 0..3 {
            let len = (0..3).map(|r| m[r][c] * m[r][c]).sum::<f32>().sqrt();
            if len.is_nan() || len <= 1e-12 {
                return Err(SceneError::Input(
                    "a glTF camera with a degenerate transform".into(),
                ));
            }
            for row in m.iter_mut().take(3) {
                row[c] /= len;
            }
        }
        Ok(Camera::from_gltf(k, m)?)
    }
}

impl MeshScene {
    pub fn triangles(&self) -> usize {
        self.draws.iter().map(|d| d.vertices.len() / 3).sum()
    }

    /// Every vertex position.
    pub fn positions(&self) -> impl Iterator<Item = [f32; 3]> + '_ {
        self.draws
            .iter()
            .flat_map(|d| d.vertices.iter().map(|v| v.position))
    }
}

/// Loads a `.gltf` or `.glb` file.
pub fn load(path: &Path) -> Result<MeshScene> {
    let bytes = stylos_fs::read_capped(path, MAX_FILE_BYTES)?;
    let folder = path.parent().unwrap_or(Path::new("."));
    load_bytes(path, &bytes, folder)
}

/// Loads glTF bytes; external files are looked up in `folder`, `path` names the file in errors.
pub fn load_bytes(path: &Path, bytes: &[u8], folder: &Path) -> Result<MeshScene> {
    let bad = |problem: String| SceneError::format(path, problem);
    check_glb_header(bytes).map_err(bad)?;
    let invalid = |e: gltf::Error| bad(format!("not a valid glTF file ({e})"));
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    // gltf 1.4 panics on a few references it does not check (found by fuzzing).
    check_references_gltf_trusts(raw.document.as_json()).map_err(bad)?;
    let gltf = gltf::Gltf {
        document: gltf::Document::from_json(raw.document.into_json()).map_err(invalid)?,
        blob: raw.blob,
    };
    let doc = &gltf.document;
    let buffers = doc
        .buffers()
        .map(|b| {
            let data = match b.source() {
                // The GLB chunk is shared by every buffer that names it, never copied.
                gltf::buffer::Source::Bin => {
                    gltf.blob.as_deref().map(Cow::Borrowed).ok_or_else(|| {
                        bad(format!(
                            "buffer {} refers to a GLB chunk that is missing",
                            b.index()
                        ))
                    })?
                }
                gltf::buffer::Source::Uri(uri) => Cow::Owned(fetch(path, folder, uri)?),
            };
            if data.len() < b.length() {
                return Err(bad(format!(
                    "buffer {} has {} bytes, {} declared",
                    b.index(),
                    data.len(),
                    b.length()
                )));
            }
            Ok(data)
        })
        .collect::<Result<Vec<_>>>()?;
    let mut scene = MeshScene::default();
    let mut texture_pixels = 0u64;
    for img in doc.images() {
        let data = match img.source() {
            gltf::image::Source::Uri { uri, .. } => fetch(path, folder, uri)?,
            gltf::image::Source::View { view, .. } => view_bytes(path, &buffers, &view)?.to_vec(),
        };
        // Each image's size is checked against what is left of the budget before decoding.
        let budget = MAX_TEXTURE_PIXELS.saturating_sub(texture_pixels);
        let decoded = stylos_fs::decode_image_within(&data, false, budget)
            .map_err(|e| bad(format!("image {}: {e}", img.index())))?
            .to_rgba8();
        texture_pixels += decoded.width() as u64 * decoded.height() as u64;
        if texture_pixels > MAX_TEXTURE_PIXELS {
            return Err(bad(format!("textures over {MAX_TEXTURE_PIXELS} pixels")));
        }
        scene.textures.push(Texture {
            width: decoded.width(),
            height: decoded.height(),
            rgba: decoded.into_raw(),
        });
    }
    // Material index 0 is glTF's default material; document materials follow.
    scene.materials.push(Material {
        base_color: [1.0; 4],
        texture: None,
        alpha: Alpha::Opaque,
    });
    let mut tex_coord_sets = vec![0u32];
    for m in doc.materials() {
        let pbr = m.pbr_metallic_roughness();
        let texture = pbr.base_color_texture().map(|info| {
            let s = info.texture().sampler();
            let wrap = |w| match w {
                gltf::texture::WrappingMode::ClampToEdge => Wrap::Clamp,
                gltf::texture::WrappingMode::MirroredRepeat => Wrap::Mirror,
                gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
            };
            let sampling = Sampling {
                repeat_u: wrap(s.wrap_s()),
                repeat_v: wrap(s.wrap_t()),
                nearest: s.mag_filter() == Some(gltf::texture::MagFilter::Nearest),
            };
            tex_coord_sets.push(info.tex_coord());
            (info.texture().source().index(), sampling)
        });
        if texture.is_none() {
            tex_coord_sets.push(0);
        }
        let alpha = match m.alpha_mode() {
            gltf::material::AlphaMode::Mask => Alpha::Mask(m.alpha_cutoff().unwrap_or(0.5)),
            _ => Alpha::Opaque,
        };
        scene.materials.push(Material {
            base_color: pbr.base_color_factor(),
            texture,
            alpha,
        });
    }
    let root = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| bad("no scene".into()))?;
    let mut draws: Vec<Vec<Vertex>> = vec![Vec::new(); scene.materials.len()];
    let mut stack: Vec<(gltf::Node, [[f32; 4]; 4], usize)> =
        root.nodes().map(|n| (n, IDENTITY, 0)).collect();
    let mut triangles = 0usize;
    let mut visits = 0usize;
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 64 {
            return Err(bad("the node hierarchy is deeper than 64 levels".into()));
        }
        // Nodes may be shared between parents: a few kilobytes can name 2^64 instances.
        visits += 1;
        if visits > MAX_NODE_INSTANCES {
            return Err(bad(format!(
                "the scene instances more than {MAX_NODE_INSTANCES} nodes"
            )));
        }
        let m = mul(&parent, &column_major(node.transform().matrix()));
        if let Some(cam) = node.camera()
            && let gltf::camera::Projection::Perspective(p) = cam.projection()
        {
            scene.cameras.push(SceneCamera {
                camera_to_world: m,
                yfov: p.yfov(),
                aspect: p.aspect_ratio(),
                znear: p.znear(),
            });
        }
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                if prim.mode() != Mode::Triangles {
                    log::warn!(
                        "{}: mesh {} has a non-triangle primitive; skipped",
                        path.display(),
                        mesh.index()
                    );
                    continue;
                }
                let material = prim.material().index().map_or(0, |i| i + 1);
                let pos_acc = prim.get(&gltf::Semantic::Positions).ok_or_else(|| {
                    bad(format!(
                        "mesh {} has a primitive without positions",
                        mesh.index()
                    ))
                })?;
                let positions =
                    read_floats(path, &buffers, &pos_acc, Dimensions::Vec3, "POSITION")?;
                let set = tex_coord_sets[material];
                let uvs = match prim.get(&gltf::Semantic::TexCoords(set)) {
                    Some(a) => Some(read_floats(
                        path,
                        &buffers,
                        &a,
                        Dimensions::Vec2,
                        "TEXCOORD",
                    )?),
                    None => None,
                };
                let colors = match prim.get(&gltf::Semantic::Colors(0)) {
                    Some(a) => Some(read_colors(path, &buffers, &a)?),
                    None => None,
                };
                for (what, len) in [
                    ("TEXCOORD", uvs.as_ref().map(|v| v.len())),
                    ("COLOR_0", colors.as_ref().map(|v| v.len())),
                ] {
                    if let Some(len) = len
                        && len != positions.len()
                    {
                        return Err(bad(format!(
                            "mesh {}: {what} has {len} values for {} vertices",
                            mesh.index(),
                            positions.len()
                        )));
                    }
                }
                let indices: Vec<u32> = match prim.indices() {
                    Some(a) => read_indices(path, &buffers, &a)?,
                    None => (0..positions.len() as u32).collect(),
                };
                if let Some(&i) = indices.iter().find(|&&i| i as usize >= positions.len()) {
                    return Err(bad(format!(
                        "mesh {}: index {i} is out of range ({} vertices)",
                        mesh.index(),
                        positions.len()
                    )));
                }
                triangles += indices.len() / 3;
                if triangles > MAX_TRIANGLES {
                    return Err(bad(format!("more than {MAX_TRIANGLES} triangles")));
                }
                let out = &mut draws[material];
                for &i in &indices[..indices.len() / 3 * 3] {
                    let i = i as usize;
                    let p = positions[i];
                    let uv = uvs.as_ref().map_or([0.0; 2], |u| [u[i][0], u[i][1]]);
                    let color = colors.as_ref().map_or([1.0; 4], |c| c[i]);
                    out.push(Vertex {
                        position: transform(&m, [p[0], p[1], p[2]]),
                        uv,
                        color,
                    });
                }
            }
        }
        for child in node.children() {
            stack.push((child, m, depth + 1));
        }
    }
    scene.draws = draws
        .into_iter()
        .enumerate()
        .filter(|(_, v)| !v.is_empty())
        .map(|(material, vertices)| Draw { material, vertices })
        .collect();
    if scene.draws.is_empty() {
        return Err(bad("the scene has no triangles".into()));
    }
    if scene.positions().any(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(bad("vertex positions are not finite".into()));
    }
    if let Some((i, _)) = scene
        .materials
        .iter()
        .enumerate()
        .find(|(_, m)| m.texture.is_some_and(|(t, _)| t >= scene.textures.len()))
    {
        return Err(bad(format!(
            "material {i} uses a texture that does not exist"
        )));
    }
    Ok(scene)
}

/// The bytes behind a URI: a base64 `data:` URI, or a relative path inside `folder`.
fn fetch(path: &Path, folder: &Path, uri: &str) -> Result<Vec<u8>> {
    let bad = |problem: String| SceneError::format(path, problem);
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, b64) = rest
            .split_once(";base64,")
            .ok_or_else(|| bad("a data: URI that is not base64".into()))?;
        return base64::engine::general_purpose::STANDARD
            .decode(b64)
            .map_err(|e| bad(format!("a data: URI with bad base64 ({e})")));
    }
    let decoded = percent_decode(uri).ok_or_else(|| bad(format!("URI `{uri}` is not valid")))?;
    let rel = Path::new(&decoded);
    let safe = !decoded.is_empty()
        && !decoded.contains(':')
        && !decoded.starts_with(['/', '\\'])
        && rel
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
    if !safe {
        return Err(bad(format!(
            "URI `{uri}` points outside the model's folder (only relative paths inside it are read)"
        )));
    }
    let file: PathBuf = folder.join(rel);
    // A link inside the folder may still lead out of it.
    let (real, base) = (file.canonicalize(), folder.canonicalize());
    match (real, base) {
        (Ok(real), Ok(base)) if real.starts_with(&base) => {
            stylos_fs::read_capped(&real, MAX_FILE_BYTES).map_err(|e| bad(format!("`{uri}`: {e}")))
        }
        (Ok(_), Ok(_)) => Err(bad(format!("URI `{uri}` leads outside the model's folder"))),
        (Err(e), _) | (_, Err(e)) => Err(bad(format!("`{uri}`: {e}"))),
    }
}

/// What the `gltf` crate's accessors take for granted, checked before its validation runs: every
/// primitive attribute names an existing accessor (its validation indexes POSITION's unchecked),
/// and every image has a source it can name.
fn check_references_gltf_trusts(root: &gltf::json::Root) -> std::result::Result<(), String> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    return Err(format!(
                        "mesh {m} primitive {p}: attribute {semantic:?} names accessor {}, of {}",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    // `Image::source` unwraps a missing mimeType or uri (found by fuzzing).
    for (i, image) in root.images.iter().enumerate() {
        match (&image.buffer_view, &image.uri, &image.mime_type) {
            (Some(view), _, Some(_)) if view.value() < root.buffer_views.len() => {}
            (Some(_), _, None) => return Err(format!("image {i}: a bufferView with no mimeType")),
            (Some(view), _, _) => {
                return Err(format!(
                    "image {i}: buffer view {} does not exist",
                    view.value()
                ));
            }
            (None, Some(_), _) => {}
            (None, None, _) => return Err(format!("image {i}: neither a uri nor a bufferView")),
        }
    }
    Ok(())
}

/// A GLB file's 12-byte header must be whole and its length field cover at least itself (the
/// `gltf` crate subtracts 12 from it unchecked).
fn check_glb_header(bytes: &[u8]) -> std::result::Result<(), String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let length = bytes
        .get(8..12)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    match length {
        Some(length) if length >= 12 => Ok(()),
        Some(length) => Err(format!("a GLB header with length {length} (at least 12)")),
        None => Err("a GLB file shorter than its 12-byte header".into()),
    }
}

fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn view_bytes<'a>(
    path: &Path,
    buffers: &'a [Cow<'_, [u8]>],
    view: &gltf::buffer::View,
) -> Result<&'a [u8]> {
    let data = &buffers[view.buffer().index()];
    data.get(view.offset()..view.offset().saturating_add(view.length()))
        .ok_or_else(|| {
            SceneError::format(
                path,
                format!("buffer view {} lies outside its buffer", view.index()),
            )
        })
}

/// The elements of an accessor as raw little-endian component bytes, bounds-checked.
fn elements<'a>(
    path: &Path,
    buffers: &'a [Cow<'_, [u8]>],
    acc: &gltf::Accessor,
    what: &str,
) -> Result<(Vec<&'a [u8]>, usize)> {
    let bad = |problem: String| {
        SceneError::format(
            path,
            format!("accessor {} ({what}): {problem}", acc.index()),
        )
    };
    if acc.sparse().is_some() {
        return Err(bad("sparse accessors are not supported".into()));
    }
    let count = acc.count();
    if count > 3 * MAX_TRIANGLES {
        return Err(bad(format!(
            "{count} elements (at most {})",
            3 * MAX_TRIANGLES
        )));
    }
    let comp = acc.data_type().size();
    let size = comp * acc.dimensions().multiplicity();
    let view = acc.view().ok_or_else(|| bad("no buffer view".into()))?;
    let bytes = view_bytes(path, buffers, &view)?;
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(bad(format!(
            "stride {stride} is smaller than an element ({size} bytes)"
        )));
    }
    let start = acc.offset();
    let end = start.checked_add(size).and_then(|first_end| {
        count.checked_sub(1).map_or(Some(first_end), |c| {
            c.checked_mul(stride)?.checked_add(first_end)
        })
    });
    if end.is_none_or(|e| e > bytes.len()) {
        return Err(bad(format!(
            "{count} elements of {size} bytes do not fit its buffer view ({} bytes)",
            bytes.len()
        )));
    }
    Ok((
        (0..count)
            .map(|i| &bytes[start + i * stride..start + i * stride + size])
            .collect(),
        comp,
    ))
}

/// A component as f32 (normalized integers mapped as glTF specifies).
fn component(data_type: DataType, normalized: bool, b: &[u8]) -> f32 {
    match (data_type, normalized) {
        (DataType::F32, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        (DataType::U8, true) => b[0] as f32 / 255.0,
        (DataType::U16, true) => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
        (DataType::I8, true) => (b[0] as i8 as f32 / 127.0).max(-1.0),
        (DataType::I16, true) => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
        (DataType::U8, false) => b[0] as f32,
        (DataType::U16, false) => u16::from_le_bytes([b[0], b[1]]) as f32,
        (DataType::I8, false) => b[0] as i8 as f32,
        (DataType::I16, false) => i16::from_le_bytes([b[0], b[1]]) as f32,
        (DataType::U32, _) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

fn read_floats(
    path: &Path,
    buffers: &[Cow<'_, [u8]>],
    acc: &gltf::Accessor,
    dims: Dimensions,
    what: &str,
) -> Result<Vec<[f32; 4]>> {
    if acc.dimensions() != dims {
        return Err(SceneError::format(
            path,
            format!(
                "accessor {} ({what}) is {:?}, expected {dims:?}",
                acc.index(),
                acc.dimensions()
            ),
        ));
    }
    let (elems, comp) = elements(path, buffers, acc, what)?;
    let n = dims.multiplicity();
    Ok(elems
        .into_iter()
        .map(|e| {
            let mut v = [0.0; 4];
            for (k, slot) in v.iter_mut().enumerate().take(n) {
                *slot = component(acc.data_type(), acc.normalized(), &e[k * comp..]);
            }
            v
        })
        .collect())
}

fn read_colors(
    path: &Path,
    buffers: &[Cow<'_, [u8]>],
    acc: &gltf::Accessor,
) -> Result<Vec<[f32; 4]>> {
    let dims = acc.dimensions();
    if !matches!(dims, Dimensions::Vec3 | Dimensions::Vec4) {
        return Err(SceneError::format(
            path,
            format!(
                "accessor {} (COLOR_0) is {dims:?}, expected Vec3 or Vec4",
                acc.index()
            ),
        ));
    }
    let mut v = read_floats(path, buffers, acc, dims, "COLOR_0")?;
    if dims == Dimensions::Vec3 {
        v.iter_mut().for_each(|c| c[3] = 1.0);
    }
    Ok(v)
}

fn read_indices(path: &Path, buffers: &[Cow<'_, [u8]>], acc: &gltf::Accessor) -> Result<Vec<u32>> {
    if acc.dimensions() != Dimensions::Scalar
        || !matches!(
            acc.data_type(),
            DataType::U8 | DataType::U16 | DataType::U32
        )
    {
        return Err(SceneError::format(
            path,
            format!(
                "accessor {} (indices) is {:?} {:?}, expected unsigned integer scalars",
                acc.index(),
                acc.data_type(),
                acc.dimensions()
            ),
        ));
    }
    let (elems, _) = elements(path, buffers, acc, "indices")?;
    Ok(elems
        .into_iter()
        .map(|e| component(acc.data_type(), false, e) as u32)
        .collect())
}

const IDENTITY: [[f32; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// glTF's column-major `m[col][row]` to row-major.
fn column_major(m: [[f32; 4]; 4]) -> [[f32; 4]; 4] {
    [0, 1, 2, 3].map(|r| [0, 1, 2, 3].map(|c| m[c][r]))
}

fn mul(a: &[[f32; 4]; 4], b: &[[f32; 4]; 4]) -> [[f32; 4]; 4] {
    [0, 1, 2, 3].map(|r| [0, 1, 2, 3].map(|c| (0..4).map(|k| a[r][k] * b[k][c]).sum()))
}

fn transform(m: &[[f32; 4]; 4], p: [f32; 3]) -> [f32; 3] {
    [0, 1, 2].map(|r| m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2] + m[r][3])
}
