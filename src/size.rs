//! `WxH` sizes as command lines take them (`--size 256x256`, `--window 1280x800`).
use std::fmt;
use std::str::FromStr;

/// A width and a height, parsed from `WxH` (either `x` or `X`, no units).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    pub width: u32,
    pub height: u32,
}

impl Size {
    pub const fn new(width: u32, height: u32) -> Self {
        Self { width, height }
    }

    /// Checks that both sides are multiples of `step` in `min..=max`, with a message naming the
    /// rule (`what` is the flag, for example `--size`).
    pub fn check(&self, what: &str, step: u32, min: u32, max: u32) -> Result<(), String> {
        let ok = |v: u32| (min..=max).contains(&v) && v.is_multiple_of(step);
        if ok(self.width) && ok(self.height) {
            Ok(())
        } else {
            Err(format!(
                "{what} {self}: sides must be multiples of {step} between {min} and {max}"
            ))
        }
    }

    pub fn pair(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}

impl fmt::Display for Size {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}x{}", self.width, self.height)
    }
}

impl FromStr for Size {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let usage = || format!("`{s}` is not WxH (for example 256x256)");
        let (w, h) = s.split_once(['x', 'X']).ok_or_else(usage)?;
        let side = |v: &str| v.trim().parse::<u32>().map_err(|_| usage());
        Ok(Self::new(side(w)?, side(h)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_check() {
        assert_eq!("256x128".parse::<Size>().unwrap(), Size::new(256, 128));
        assert_eq!("64X64".parse::<Size>().unwrap(), Size::new(64, 64));
        for bad in ["", "256", "x256", "256x", "-4x4", "4x4x4", "big", "1e3x4"] {
            assert!(bad.parse::<Size>().is_err(), "{bad}");
        }
        assert!(Size::new(256, 256).check("--size", 4, 32, 4096).is_ok());
        let e = Size::new(250, 250)
            .check("--size", 4, 32, 4096)
            .unwrap_err();
        assert!(e.contains("250x250") && e.contains("multiples of 4"), "{e}");
        assert!(Size::new(28, 4200).check("--size", 14, 28, 4088).is_err());
    }
}
