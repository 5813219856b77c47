//! Writing into a user's folders without ever losing their files.
//!
//! - [`write_atomic`] and [`write_atomic_with`] write a file under a temporary name beside it and
//!   rename it into place, so a reader never sees half a file and a failed write leaves nothing.
//! - [`OutputFolder`] builds a whole output folder under a unique temporary sibling
//!   (`<out>.partial-<pid>`) and renames it into place at the end; it refuses targets that could
//!   hold a user's data (`.`, `..`, `/`, the home folder, a folder above the current one, an existing
//!   folder Stylos-rs did not write) and replaces an existing folder only when it is a previous
//!   Stylos-rs output (its `run.json` says `"generator": "stylos-rs"`, see [`marker`]).
//! - [`interrupt`]: every temporary path made here is registered while it exists; after
//!   [`interrupt::install`] a Ctrl-C (SIGINT, SIGTERM, SIGHUP) removes them and exits with 130.
//! - [`decode_image`]: images decoded under a pixel cap read from the header, for every reader of
//!   images in the workspace; [`read_capped`]: whole files read under a size cap.
mod atomic;
mod capped_read;
mod error;
mod image_input;
pub mod interrupt;
pub mod marker;
mod output_folder;
mod target;

pub use atomic::{write_atomic, write_atomic_with};
pub use capped_read::read_capped;
pub use error::{FsError, Result};
pub use image_input::{
    ImageInputError, MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE, decode_image, decode_image_within,
};
pub use output_folder::{ExportFolder, OutputFolder};
pub use target::check_target;
