use stylos_splat::camera::{Camera, Intrinsics};

use crate::{Result, SceneError};

/// An 8-bit RGB image, row-major, three bytes per pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb8 {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl Rgb8 {
    pub fn new(width: u32, height: u32, data: Vec<u8>) -> Result<Self> {
        if data.len() != 3 * width as usize * height as usize || width == 0 || height == 0 {
            return Err(SceneError::Input(format!(
                "{} bytes are not a {width}×{height} RGB image",
                data.len()
            )));
        }
        Ok(Self {
            width,
            height,
            data,
        })
    }

    /// From linear values in [0, 1] (three per pixel), rounded to the nearest step.
    pub fn from_unit(width: u32, height: u32, rgb: impl IntoIterator<Item = f32>) -> Result<Self> {
        let data = rgb
            .into_iter()
            .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect();
        Self::new(width, height, data)
    }

    /// From one planar image `[3, height, width]` of values in [0, 1] (what the networks output).
    pub fn from_planar_unit(width: u32, height: u32, planar: &[f32]) -> Result<Self> {
        let plane = (width * height) as usize;
        if planar.len() != 3 * plane {
            return Err(SceneError::Input(format!(
                "{} planar values are not an RGB image of {width}×{height}",
                planar.len()
            )));
        }
        Self::from_unit(
            width,
            height,
            (0..plane).flat_map(|p| [planar[p], planar[plane + p], planar[2 * plane + p]]),
        )
    }

    /// A contact sheet: cells of `tile_w × tile_h` in rows, `gap` white pixels apart, on a white
    /// sheet as wide as the longest row. Empty cells stay white; larger images are cropped.
    pub fn sheet(
        rows: &[Vec<Option<&Rgb8>>],
        (tile_w, tile_h): (u32, u32),
        gap: u32,
    ) -> Result<Self> {
        let cols = rows.iter().map(Vec::len).max().unwrap_or(0) as u32;
        if cols == 0 || tile_w == 0 || tile_h == 0 {
            return Err(SceneError::Input("a contact sheet without tiles".into()));
        }
        let (w, h) = (
            cols * (tile_w + gap) - gap,
            rows.len() as u32 * (tile_h + gap) - gap,
        );
        let mut data = vec![255u8; 3 * (w * h) as usize];
        for (r, row) in rows.iter().enumerate() {
            for (c, tile) in row.iter().enumerate() {
                let Some(t) = tile else { continue };
                let (x0, y0) = (c as u32 * (tile_w + gap), r as u32 * (tile_h + gap));
                for y in 0..tile_h.min(t.height) {
                    let src = 3 * (y * t.width) as usize;
                    let dst = 3 * ((y0 + y) * w + x0) as usize;
                    let n = 3 * tile_w.min(t.width) as usize;
                    data[dst..dst + n].copy_from_slice(&t.data[src..src + n]);
                }
            }
        }
        Self::new(w, h, data)
    }

    /// Planar `[3, h, w]` values in [0, 1], the networks' input layout.
    pub fn planar(&self) -> Vec<f32> {
        let plane = (self.width * self.height) as usize;
        let mut out = vec![0.0; 3 * plane];
        for (i, px) in self.data.chunks_exact(3).enumerate() {
            for c in 0..3 {
                out[c * plane + i] = px[c] as f32 / 255.0;
            }
        }
        out
    }
}

/// One view of the content: what the stylizer sees.
#[derive(Clone, Debug, PartialEq)]
pub struct ContentView {
    pub rgb: Rgb8,
    /// Distance along the camera's z axis per pixel (row-major), in scene units; 0 where nothing was
    /// hit. Absent for sources without depth (photos).
    pub depth: Option<Vec<f32>>,
    /// Where the view was taken from, when the source knows it.
    pub camera: Option<Camera>,
}

impl ContentView {
    pub fn width(&self) -> u32 {
        self.rgb.width
    }

    pub fn height(&self) -> u32 {
        self.rgb.height
    }

    /// Whether pixel `i` (row-major) shows a surface: depth present and positive.
    pub fn valid(&self, i: usize) -> bool {
        self.depth.as_ref().is_some_and(|d| d[i] > 0.0)
    }

    /// The world point seen at pixel (x, y) (its centre), from depth and camera.
    pub fn unproject(&self, x: u32, y: u32) -> Option<[f32; 3]> {
        let cam = self.camera.as_ref()?;
        let z = *self.depth.as_ref()?.get((y * self.width() + x) as usize)?;
        unproject_with(&cam.camera_to_world(), &cam.intrinsics, x, y, z)
    }

    /// [`unproject`](Self::unproject) of every pixel (row-major), the camera inverted once.
    pub fn points(&self) -> Vec<Option<[f32; 3]>> {
        let (Some(cam), Some(depth)) = (self.camera.as_ref(), self.depth.as_ref()) else {
            return vec![None; (self.width() * self.height()) as usize];
        };
        let c2w = cam.camera_to_world();
        let w = self.width();
        depth
            .iter()
            .enumerate()
            .map(|(i, &z)| unproject_with(&c2w, &cam.intrinsics, i as u32 % w, i as u32 / w, z))
            .collect()
    }

    /// Checks that the parts agree in size.
    pub fn validate(&self) -> Result<()> {
        let n = (self.width() * self.height()) as usize;
        if let Some(d) = &self.depth
            && d.len() != n
        {
            return Err(SceneError::Input(format!(
                "a {}×{} view has {} depth values",
                self.width(),
                self.height(),
                d.len()
            )));
        }
        if let Some(c) = &self.camera
            && (c.intrinsics.width, c.intrinsics.height) != (self.width(), self.height())
        {
            return Err(SceneError::Input(format!(
                "a {}×{} view has a camera for {}×{}",
                self.width(),
                self.height(),
                c.intrinsics.width,
                c.intrinsics.height
            )));
        }
        Ok(())
    }
}

/// The world point at depth `z` through the centre of pixel (x, y); `None` for no surface.
fn unproject_with(c2w: &[[f32; 4]; 4], k: &Intrinsics, x: u32, y: u32, z: f32) -> Option<[f32; 3]> {
    // NaN counts as no surface.
    if z.is_nan() || z <= 0.0 {
        return None;
    }
    let pc = [
        (x as f32 + 0.5 - k.cx) / k.fx * z,
        (y as f32 + 0.5 - k.cy) / k.fy * z,
        z,
    ];
    Some([0, 1, 2].map(|r| c2w[r][0] * pc[0] + c2w[r][1] * pc[1] + c2w[r][2] * pc[2] + c2w[r][3]))
}
