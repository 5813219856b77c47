//! The style gallery: the 26 built-in styles of the multi-style network, the shipped style images
//! and the user's own images, each with a swatch (the style applied to a neutral image) and, for
//! images, its cached 100-d embedding.
use stylos::model::default_style::{BUILTIN_STYLES, RgbImage, StyleEmbedding};
use stylos::scene::Rgb8;

/// Side of a swatch, pixels (a multiple of 4, as the networks need).
pub const SWATCH: usize = 96;

/// The shipped style images, bundled so that the web demo has them too.
const SHIPPED: [(&str, &[u8]); 3] = [
    (
        "Swirls",
        include_bytes!("../../../assets/styles/swirls.png"),
    ),
    (
        "Mosaic",
        include_bytes!("../../../assets/styles/mosaic.png"),
    ),
    (
        "Ink hatch",
        include_bytes!("../../../assets/styles/ink_hatch.png"),
    ),
];

/// Where a style comes from.
#[derive(Clone, Debug)]
pub enum StyleSource {
    /// One of the multi-style network's 26 styles.
    Builtin(usize),
    /// An image, applied by the arbitrary-style network.
    Image(RgbImage),
}

/// One gallery entry.
#[derive(Clone, Debug)]
pub struct StyleEntry {
    pub name: String,
    pub source: StyleSource,
    /// The style applied to [`neutral_image`].
    pub swatch: Option<Rgb8>,
    /// The image's embedding, once computed.
    pub embedding: Option<StyleEmbedding>,
}

impl StyleEntry {
    pub fn is_builtin(&self) -> bool {
        matches!(self.source, StyleSource::Builtin(_))
    }
}

/// Every style the viewer offers, built-ins first.
#[derive(Clone, Debug)]
pub struct StyleLibrary {
    pub entries: Vec<StyleEntry>,
}

impl Default for StyleLibrary {
    fn default() -> Self {
        let mut entries: Vec<StyleEntry> = (0..BUILTIN_STYLES)
            .map(|k| StyleEntry {
                name: format!("Built-in {}", k + 1),
                source: StyleSource::Builtin(k),
                swatch: None,
                embedding: None,
            })
            .collect();
        for (name, bytes) in SHIPPED {
            // The shipped images are part of the program; one that fails to decode is a build bug.
            match RgbImage::decode(bytes) {
                Ok(image) => entries.push(StyleEntry {
                    name: name.to_string(),
                    source: StyleSource::Image(image),
                    swatch: None,
                    embedding: None,
                }),
                Err(e) => log::error!("shipped style {name}: {e}"),
            }
        }
        Self { entries }
    }
}

impl StyleLibrary {
    /// Adds an image style from encoded bytes (PNG or JPEG); its index.
    pub fn add_image(&mut self, name: &str, bytes: &[u8]) -> Result<usize, String> {
        let image = RgbImage::decode(bytes).map_err(|e| format!("{name}: {e}"))?;
        self.entries.push(StyleEntry {
            name: name.to_string(),
            source: StyleSource::Image(image),
            swatch: None,
            embedding: None,
        });
        Ok(self.entries.len() - 1)
    }

    /// The index of the first shipped image style.
    pub fn first_image(&self) -> usize {
        self.entries
            .iter()
            .position(|e| !e.is_builtin())
            .unwrap_or(0)
    }

    /// Entries without a swatch yet.
    pub fn missing_swatches(&self) -> Vec<usize> {
        (0..self.entries.len())
            .filter(|&i| self.entries[i].swatch.is_none())
            .collect()
    }
}

/// The neutral image swatches are rendered on: a soft grey sphere lit from the top left over a
/// lighter ground, so a style shows its palette, its strokes and how it treats shading.
pub fn neutral_image() -> Rgb8 {
    let n = SWATCH as u32;
    let mut data = Vec::with_capacity(3 * SWATCH * SWATCH);
    for y in 0..n {
        for x in 0..n {
            let u = (x as f32 + 0.5) / n as f32 * 2.0 - 1.0;
            let v = (y as f32 + 0.5) / n as f32 * 2.0 - 1.0;
            let r2 = (u * u + v * v) / 0.55;
            let g = if r2 < 1.0 {
                let z = (1.0 - r2).sqrt();
                // Lambert with a light from (−1, −1, 1.5).
                let l = (-u * 0.5 - v * 0.5 + z * 0.75) / (0.5f32 * 0.5 * 2.0 + 0.5625).sqrt();
                0.25 + 0.6 * l.max(0.0)
            } else {
                0.78 - 0.12 * (v + 1.0) / 2.0
            };
            let c = (g.clamp(0.0, 1.0) * 255.0).round() as u8;
            data.extend([c, c, c]);
        }
    }
    Rgb8 {
        width: n,
        height: n,
        data,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_library_has_every_builtin_and_the_shipped_images() {
        let l = StyleLibrary::default();
        assert_eq!(l.entries.len(), BUILTIN_STYLES + SHIPPED.len());
        assert_eq!(l.first_image(), BUILTIN_STYLES);
        assert_eq!(l.missing_swatches().len(), l.entries.len());
    }

    #[test]
    fn a_bad_image_is_an_error_naming_it() {
        let mut l = StyleLibrary::default();
        let e = l.add_image("notes.txt", b"not an image").unwrap_err();
        assert!(e.starts_with("notes.txt"), "{e}");
    }

    #[test]
    fn the_neutral_image_has_shading() {
        let img = neutral_image();
        assert_eq!(img.data.len(), 3 * SWATCH * SWATCH);
        let (lo, hi) = img
            .data
            .iter()
            .fold((255u8, 0u8), |(a, b), &v| (a.min(v), b.max(v)));
        assert!(hi - lo > 100, "{lo}..{hi}");
    }
}
