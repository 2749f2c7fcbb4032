//! The text font of every picture: DejaVu Sans embedded in the binary (assets/fonts; its license
//! is beside it), so no system font is looked up.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend, IntoFont};
use plotters::style::FontStyle;
use std::ops::RangeInclusive;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded font as plotters' "sans-serif" (once per process).
pub fn register_fonts() -> anyhow::Result<()> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *ONCE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    anyhow::ensure!(ok, "the embedded font DejaVuSans.ttf could not be loaded");
    Ok(())
}

/// The largest of `sizes` [px] at which `text` is at most `width` px wide in this font, if any:
/// how a title is fitted to its picture (a chart's caption, a scene's title).
pub fn largest_fitting_size<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    sizes: RangeInclusive<u32>,
    width: u32,
) -> Result<Option<u32>, DrawingAreaErrorKind<DB::ErrorType>> {
    for size in sizes.rev() {
        let style = ("sans-serif", size).into_font().into();
        if root.estimate_text_size(text, &style)?.0 <= width {
            return Ok(Some(size));
        }
    }
    Ok(None)
}
