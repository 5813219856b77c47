//! `render`'s command line, checked whole before anything starts: clap refuses malformed and
//! out-of-range values (exit code 2), [`Args::validate`] the rules that span several flags.
use std::path::PathBuf;

use clap::{CommandFactory, Parser, ValueEnum, error::ErrorKind};
use serde::Serialize;
use stylos::pipeline::Norm;
use stylos::size::Size;

/// The built-in style used when none is given.
pub const DEFAULT_BUILTIN_STYLE: u8 = 7;
/// The 26 built-in styles are numbered 0..BUILTIN_STYLES.
pub const BUILTIN_STYLES: u8 = 26;

#[derive(Parser, Debug, Serialize)]
#[command(
    name = "render",
    version,
    about = "Stylize a 3D scene: content + style → stylized 3D Gaussians → files"
)]
pub struct Args {
    /// Content: a glTF scene (.gltf/.glb), a 3DGS .ply or an RGB-D folder. Default: the shipped scene.
    #[arg(long)]
    pub content: Option<PathBuf>,
    /// Content views to stylize (1..=64).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub views: u32,
    /// Size of the content views and renders, WxH: multiples of 4, 256x256 by default; with
    /// --model multiples of 14, 448x448 by default (the original's preprocessing).
    #[arg(long, value_parser = parse_size)]
    #[serde(serialize_with = "as_text")]
    pub size: Option<Size>,
    /// Style image (PNG or JPEG), applied by the arbitrary-style network.
    #[arg(long, conflicts_with = "builtin_style")]
    pub style: Option<PathBuf>,
    /// One of the 26 built-in styles (0..=25).
    #[arg(long, value_parser = clap::value_parser!(u8).range(0..BUILTIN_STYLES as i64))]
    pub builtin_style: Option<u8>,
    /// A second style to blend with: an image path (with --style or --model), or a built-in style
    /// number.
    #[arg(long)]
    pub blend: Option<String>,
    /// Blend factor toward --blend (0 = the style, 1 = the blend style).
    #[arg(long, default_value_t = 0.5, value_parser = unit_interval)]
    pub mix: f32,
    /// Style strength for image styles (1 = full style, 0 = the content's own look).
    #[arg(long, default_value_t = 1.0, value_parser = unit_interval)]
    pub strength: f32,
    /// Instance-norm statistics: per view, all views pooled, or each 3D point once.
    #[arg(long, value_enum, default_value_t = NormArg::Voxel)]
    pub norm: NormArg,
    /// Fusion voxel size in scene units (default: twice the median pixel footprint).
    #[arg(long, value_parser = positive)]
    pub voxel_size: Option<f32>,
    /// Frames of the orbit render (1..=3600).
    #[arg(long, default_value_t = 36, value_parser = clap::value_parser!(u32).range(1..=3600))]
    pub frames: u32,
    /// Output folder: new, or a previous output of this tool with --overwrite.
    #[arg(long, default_value = "stylos-out")]
    pub out: PathBuf,
    /// Replace an existing output folder (only one that a previous run wrote).
    #[arg(long)]
    pub overwrite: bool,
    /// Measure multi-view consistency (warp RMSE of the renders, and of a per-view 2D stylization).
    #[arg(long)]
    pub metrics: bool,
    /// A Stylos checkpoint folder (config.json + model.safetensors): run the paper's network on the
    /// photos of --content (unposed) with --style (default: the shipped swirls painting).
    #[arg(long, conflicts_with_all = ["builtin_style", "metrics"], requires = "content")]
    pub model: Option<PathBuf>,
}

/// `--norm`, as clap names its values.
#[derive(Clone, Copy, Debug, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NormArg {
    /// Per view, as the networks were trained.
    Image,
    /// All views pooled.
    Scene,
    /// Pooled, each 3D point counted once.
    Voxel,
}

impl From<NormArg> for Norm {
    fn from(n: NormArg) -> Self {
        match n {
            NormArg::Image => Norm::Image,
            NormArg::Scene => Norm::Scene,
            NormArg::Voxel => Norm::Voxel,
        }
    }
}

/// What `--blend` names, once checked.
#[derive(Debug, Clone, PartialEq)]
pub enum Blend {
    Image(PathBuf),
    Builtin(u8),
}

impl Args {
    /// The view and render size (the default depends on --model).
    pub fn frame_size(&self) -> (u32, u32) {
        match (&self.size, &self.model) {
            (Some(s), _) => s.pair(),
            (None, None) => (256, 256),
            (None, Some(_)) => (448, 448),
        }
    }

    /// The chosen built-in style (the default when no image style is given).
    pub fn builtin(&self) -> u8 {
        self.builtin_style.unwrap_or(DEFAULT_BUILTIN_STYLE)
    }

    /// `--blend`, read as an image path with image styles and as a style number otherwise.
    pub fn blend(&self) -> Option<Blend> {
        let b = self.blend.as_ref()?;
        Some(if self.style.is_some() || self.model.is_some() {
            Blend::Image(PathBuf::from(b))
        } else {
            Blend::Builtin(b.parse().unwrap_or(u8::MAX))
        })
    }

    /// The rules that span flags, and the input files' existence, checked before any work; a
    /// failure exits like clap's own errors (one line, exit code 2).
    pub fn validate(&self) -> Result<(), clap::Error> {
        let fail = |kind: ErrorKind, msg: String| Err(Args::command().error(kind, msg));
        if let Some(s) = &self.size {
            let rule = match self.model {
                None => s.check("--size", 4, 32, 4096),
                Some(_) => s
                    .check("--size", 14, 28, 4088)
                    .map_err(|e| format!("{e} (with --model)")),
            };
            if let Err(e) = rule {
                return fail(ErrorKind::ValueValidation, e);
            }
        }
        match self.blend() {
            Some(Blend::Builtin(k)) if k >= BUILTIN_STYLES => {
                return fail(
                    ErrorKind::ValueValidation,
                    format!(
                        "--blend {}: with a built-in style, --blend takes a style number 0..={}",
                        self.blend.as_deref().unwrap_or(""),
                        BUILTIN_STYLES - 1
                    ),
                );
            }
            Some(Blend::Image(p)) => self.must_exist("--blend", &p)?,
            _ => {}
        }
        for (flag, path) in [
            ("--content", &self.content),
            ("--style", &self.style),
            ("--model", &self.model),
        ] {
            if let Some(p) = path {
                self.must_exist(flag, p)?;
            }
        }
        Ok(())
    }

    fn must_exist(&self, flag: &str, path: &std::path::Path) -> Result<(), clap::Error> {
        let problem = match std::fs::metadata(path) {
            Ok(_) => return Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => "no such file or folder".into(),
            Err(e) => e.to_string(),
        };
        Err(Args::command().error(
            ErrorKind::ValueValidation,
            format!("{flag} {}: {problem}", path.display()),
        ))
    }
}

/// Prints a usage error as one line (clap's own text, without its usage block) and exits with 2;
/// help and version print as clap prints them.
pub fn exit_with(e: clap::Error) -> ! {
    use clap::error::ErrorKind::{
        DisplayHelp, DisplayHelpOnMissingArgumentOrSubcommand, DisplayVersion,
    };
    if matches!(
        e.kind(),
        DisplayHelp | DisplayVersion | DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit();
    }
    eprintln!("{}", one_line(&e.to_string()));
    std::process::exit(2);
}

/// Clap's message without the usage block and the pointer to --help, on one line.
fn one_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

fn parse_size(s: &str) -> Result<Size, String> {
    s.parse()
}

fn unit_interval(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}` is not a number between 0 and 1")),
    }
}

fn positive(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a positive number")),
    }
}

fn as_text<S: serde::Serializer>(v: &Option<Size>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(size) => s.serialize_str(&size.to_string()),
        None => s.serialize_none(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Args, clap::Error> {
        let a = Args::try_parse_from(std::iter::once("render").chain(args.iter().copied()))?;
        a.validate()?;
        Ok(a)
    }

    #[test]
    fn out_of_range_and_malformed_values_are_usage_errors() {
        for bad in [
            &["--builtin-style", "26"][..],
            &["--size", "250x250"],
            &["--size", "big"],
            &["--size", "20x20"],
            &["--views", "0"],
            &["--views", "65"],
            &["--frames", "0"],
            &["--mix", "1.5"],
            &["--strength", "-0.1"],
            &["--mix", "NaN"],
            &["--norm", "pixel"],
            &["--voxel-size", "0"],
            &["--voxel-size", "inf"],
            &["--blend", "26"],
            &["--blend", "mosaic"],
            &["--style", "/no/such/style.png"],
            &["--content", "/no/such/scene.glb"],
            &["--model", "/no/such/ckpt"],
            &["--style", "a.png", "--builtin-style", "3"],
            &["--metrics", "--model", "m", "--content", "c"],
            &["--size", "448x448", "--model", "."],
        ] {
            let e = parse(bad)
                .err()
                .unwrap_or_else(|| panic!("{bad:?} accepted"));
            assert_eq!(e.exit_code(), 2, "{bad:?}: {e}");
        }
    }

    #[test]
    fn usage_errors_print_as_one_line() {
        let e = parse(&["--norm", "pixel"]).err().unwrap();
        let line = one_line(&e.to_string());
        assert!(!line.contains('\n'), "{line}");
        assert!(line.starts_with("error: invalid value 'pixel'"), "{line}");
        assert!(line.contains("image, scene, voxel"), "{line}");
        assert!(!line.contains("--help"), "{line}");
    }

    #[test]
    fn good_values_parse() {
        let a = parse(&["--builtin-style", "25", "--blend", "0", "--mix", "0.25"]).unwrap();
        assert_eq!(a.builtin(), 25);
        assert_eq!(a.blend(), Some(Blend::Builtin(0)));
        let a = parse(&["--size", "64x32", "--norm", "scene"]).unwrap();
        assert_eq!(a.frame_size(), (64, 32));
        assert!(matches!(Norm::from(a.norm), Norm::Scene));
        assert_eq!(parse(&[]).unwrap().builtin(), DEFAULT_BUILTIN_STYLE);
    }

    #[test]
    fn arguments_serialize_as_structured_json() {
        let a = parse(&["--size", "64x32", "--views", "3", "--norm", "image"]).unwrap();
        let v = serde_json::to_value(&a).unwrap();
        assert_eq!(v["size"], "64x32");
        assert_eq!(v["views"], 3);
        assert_eq!(v["norm"], "image");
        assert_eq!(v["out"], "stylos-out");
        assert_eq!(v["content"], serde_json::Value::Null);
    }
}
