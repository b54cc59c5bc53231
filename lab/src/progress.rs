//! Progress bars of the long-running commands (stderr; hidden when the command is quiet).
use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `len` steps counted in `unit` ("views", "panoramas"), drawn only when `visible`.
pub fn bar(len: u64, unit: &str, visible: bool) -> ProgressBar {
    let bar = if visible { ProgressBar::new(len) } else { ProgressBar::hidden() };
    let template = format!("{{bar:40}} {{pos}}/{{len}} {unit} {{per_sec}} eta {{eta}}");
    bar.set_style(ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar
}
