//! Style embeddings as values: the 100-d vector of an arbitrary style image and the 26-d mix of the
//! built-in styles. Both can be blended, and both networks are affine in them up to the
//! normalisation, so blends interpolate smoothly.
use std::collections::HashMap;
use std::hash::{Hash, Hasher};

use super::{BUILTIN_STYLES, EMBEDDING_DIM, Result, StyleError};

/// `(1 − t)·a + t·b`, in f32 as the original package computes it.
fn lerp(a: &[f32], b: &[f32], t: f32) -> Vec<f32> {
    a.iter()
        .zip(b)
        .map(|(&x, &y)| (1.0 - t) * x + t * y)
        .collect()
}

fn check_t(t: f32, what: &str) -> Result<()> {
    if t.is_finite() {
        Ok(())
    } else {
        Err(StyleError::Input(format!("{what} must be finite, got {t}")))
    }
}

/// The 100-d style vector of one style image (the output of [`super::StylePredictor`]).
#[derive(Clone, Debug, PartialEq)]
pub struct StyleEmbedding(Vec<f32>);

impl StyleEmbedding {
    pub fn new(values: Vec<f32>) -> Result<Self> {
        if values.len() != EMBEDDING_DIM || values.iter().any(|v| !v.is_finite()) {
            return Err(StyleError::Input(format!(
                "a style embedding has {EMBEDDING_DIM} finite values, got {} values",
                values.len()
            )));
        }
        Ok(Self(values))
    }

    pub fn values(&self) -> &[f32] {
        &self.0
    }

    /// `(1 − t)·self + t·other`: t = 0 is this style, t = 1 the other.
    pub fn blend(&self, other: &Self, t: f32) -> Result<Self> {
        check_t(t, "blend factor")?;
        Ok(Self(lerp(&self.0, &other.0, t)))
    }

    /// `s·self + (1 − s)·own`, where `own` is the content image's own embedding: s = 1 is the full
    /// style, s = 0 leaves the content close to itself (the arbitrary-stylization "strength").
    pub fn with_strength(&self, own: &Self, s: f32) -> Result<Self> {
        check_t(s, "style strength")?;
        Ok(Self(
            self.0
                .iter()
                .zip(&own.0)
                .map(|(&v, &o)| s * v + (1.0 - s) * o)
                .collect(),
        ))
    }
}

/// Weights of the 26 built-in styles of [`super::MultiStyle26`], used as given by the network.
#[derive(Clone, Debug, PartialEq)]
pub struct StyleMix(Vec<f32>);

impl StyleMix {
    /// Built-in style `index` alone.
    pub fn single(index: usize) -> Result<Self> {
        Self::from_weights(&[(index, 1.0)])
    }

    /// `(style, weight)` pairs, normalised to sum 1 (as the original package does). Negative, non-finite
    /// or all-zero weights and styles past 25 are errors.
    pub fn from_weights(pairs: &[(usize, f32)]) -> Result<Self> {
        let mut w = [0.0f32; BUILTIN_STYLES];
        for &(i, v) in pairs {
            if i >= BUILTIN_STYLES {
                return Err(StyleError::Input(format!(
                    "built-in style {i} does not exist (there are {BUILTIN_STYLES}, numbered from 0)"
                )));
            }
            if !(v.is_finite() && v >= 0.0) {
                return Err(StyleError::Input(format!(
                    "style weight {v} for style {i} must be finite and not negative"
                )));
            }
            w[i] += v;
        }
        let sum: f32 = w.iter().sum();
        if sum <= 0.0 {
            return Err(StyleError::Input("style weights are all zero".into()));
        }
        Ok(Self(w.iter().map(|v| v / sum).collect()))
    }

    /// A mix exactly as given (26 finite values; no normalisation).
    pub fn raw(values: Vec<f32>) -> Result<Self> {
        if values.len() != BUILTIN_STYLES || values.iter().any(|v| !v.is_finite()) {
            return Err(StyleError::Input(format!(
                "a style mix has {BUILTIN_STYLES} finite weights, got {} values",
                values.len()
            )));
        }
        Ok(Self(values))
    }

    /// Parses `"3"` or `"3:0.5,12:0.5"` (style:weight pairs, normalised to sum 1).
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || {
            StyleError::Input(format!(
                "style mix `{text}`: expected `N` or `N:weight,N:weight` with N in 0..{BUILTIN_STYLES}"
            ))
        };
        let pairs = text
            .split(',')
            .map(|part| {
                let mut it = part.trim().splitn(2, ':');
                let i = it
                    .next()
                    .and_then(|s| s.trim().parse().ok())
                    .ok_or_else(bad)?;
                let w = match it.next() {
                    Some(s) => s.trim().parse().map_err(|_| bad())?,
                    None => 1.0,
                };
                Ok((i, w))
            })
            .collect::<Result<Vec<_>>>()?;
        Self::from_weights(&pairs)
    }

    pub fn values(&self) -> &[f32] {
        &self.0
    }

    /// `(1 − t)·self + t·other`.
    pub fn blend(&self, other: &Self, t: f32) -> Result<Self> {
        check_t(t, "blend factor")?;
        Ok(Self(lerp(&self.0, &other.0, t)))
    }

    /// `s·self + (1 − s)·base`: the mix moved only part of the way from `base`.
    pub fn with_strength(&self, base: &Self, s: f32) -> Result<Self> {
        base.blend(self, s)
    }
}

/// Embeddings computed once per style image, keyed by the image's pixels.
#[derive(Debug, Default)]
pub struct StyleCache {
    entries: HashMap<u64, StyleEmbedding>,
}

impl StyleCache {
    pub fn new() -> Self {
        Self::default()
    }

    /// A key for an RGB image: its size and pixels.
    pub fn key(width: usize, height: usize, rgb: &[u8]) -> u64 {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (width, height).hash(&mut h);
        rgb.hash(&mut h);
        h.finish()
    }

    pub fn get(&self, key: u64) -> Option<&StyleEmbedding> {
        self.entries.get(&key)
    }

    /// The cached embedding for `key`, computing it with `make` the first time.
    pub fn get_or_insert_with(
        &mut self,
        key: u64,
        make: impl FnOnce() -> Result<StyleEmbedding>,
    ) -> Result<&StyleEmbedding> {
        Ok(match self.entries.entry(key) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(v) => v.insert(make()?),
        })
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mixes_are_normalised_and_validated() {
        let m = StyleMix::parse("3:1, 12:3").unwrap();
        assert_eq!(m.values()[3], 0.25);
        assert_eq!(m.values()[12], 0.75);
        assert_eq!(StyleMix::parse("7").unwrap(), StyleMix::single(7).unwrap());
        for bad in ["26", "1:-1", "0:0", "x", "1:y", ""] {
            assert!(StyleMix::parse(bad).is_err(), "{bad}");
        }
        let a = StyleMix::single(0).unwrap();
        let b = StyleMix::single(1).unwrap();
        let h = a.blend(&b, 0.25).unwrap();
        assert_eq!((h.values()[0], h.values()[1]), (0.75, 0.25));
        assert_eq!(b.with_strength(&a, 0.25).unwrap(), h);
    }

    #[test]
    fn embeddings_blend_and_cache() {
        let a = StyleEmbedding::new(vec![1.0; 100]).unwrap();
        let b = StyleEmbedding::new(vec![3.0; 100]).unwrap();
        assert_eq!(a.blend(&b, 0.5).unwrap().values()[7], 2.0);
        assert_eq!(b.with_strength(&a, 0.25).unwrap().values()[0], 1.5);
        assert!(StyleEmbedding::new(vec![0.0; 99]).is_err());
        assert!(StyleEmbedding::new(vec![f32::NAN; 100]).is_err());
        assert!(a.blend(&b, f32::INFINITY).is_err());
        let mut cache = StyleCache::new();
        let k = StyleCache::key(1, 1, &[1, 2, 3]);
        let mut calls = 0;
        for _ in 0..3 {
            cache
                .get_or_insert_with(k, || {
                    calls += 1;
                    Ok(a.clone())
                })
                .unwrap();
        }
        assert_eq!((calls, cache.len()), (1, 1));
        assert_ne!(k, StyleCache::key(1, 1, &[1, 2, 4]));
    }
}
