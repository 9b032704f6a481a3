//! What the commands' charts share: the font, compiled in so that a chart draws the same on
//! every machine, the white page written as PNG, and the legend's box.

use std::path::Path;

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

/// Draws a chart of `size` pixels on a white page with `draw` and writes it to `path` as PNG.
pub fn write_png(
    path: &Path,
    size: (u32, u32),
    draw: impl for<'b> FnOnce(&DrawingArea<BitMapBackend<'b>, Shift>) -> Result<(), String>,
) -> anyhow::Result<()> {
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        register_font();
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|()| draw(&root))
            .and_then(|()| root.present().map_err(|e| e.to_string()))
            .map_err(|e| anyhow::anyhow!("{}: cannot draw the chart: {e}", path.display()))?;
    }
    Ok(crowd::asset::output::write_png_rgb(
        path, size.0, size.1, &rgb,
    )?)
}

/// Makes "sans-serif" DejaVu Sans, from the binary.
pub fn register_font() {
    // Fails only if the font is registered already, which is then the one in force.
    let _ =
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
}

/// The series' labels in a white box with a black border, at `position`.
pub fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    font_size: u32,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .label_font(("sans-serif", font_size))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(|e| e.to_string())
}
