//! Figures with plotters: every figure is drawn once by a function generic over the backend
//! and written both as PNG (bitmap backend, text with the embedded DejaVu Sans, no system
//! fonts) and as SVG (for the paper), each written atomically.

pub mod band_view;
pub mod bars_view;
pub mod dataset_view;
pub mod geometry;
pub mod histogram_view;
pub mod plan_view;
pub mod rollouts_view;
pub mod scene_view;
pub mod timeline_view;

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::files::{self, WriteError};

/// A figure that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("drawing {figure}: {message}")]
    Draw { figure: String, message: String },
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// The font family every figure uses.
pub const FONT: &str = "sans-serif";

/// Registers the embedded DejaVu Sans as [`FONT`] (once per process).
fn register_fonts() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
        plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans Bold is a valid font"));
    });
}

/// Tick labels in metres with two decimals, without the "-0.00" that rounding a tiny
/// negative gives.
pub fn tick_label(value: &f64) -> String {
    let rounded = (value * 100.0).round() / 100.0;
    format!("{:.2}", if rounded == 0.0 { 0.0 } else { rounded })
}

/// The legend every figure uses: the series labels at `position`, on a translucent white box.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(|error| error.to_string())
}

/// Draws a figure on any backend. Implementors draw on the given root area.
pub trait Figure {
    /// Pixel size (width, height).
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Writes `figure` to `base.png` and `base.svg`; returns both paths.
pub fn save(figure: &impl Figure, base: &Path) -> Result<[PathBuf; 2], PlotError> {
    register_fonts();
    let png = base.with_extension("png");
    let svg = base.with_extension("svg");
    let failed = |message: String| PlotError::Draw {
        figure: base.display().to_string(),
        message,
    };
    if let Some(parent) = base.parent() {
        files::create_dir_all(parent).map_err(|source| WriteError {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    let temporary_png = files::temporary_path(&png);
    let drawn = (|| {
        let root = BitMapBackend::new(&temporary_png, figure.size()).into_drawing_area();
        figure.draw(&root).map_err(failed)?;
        root.present().map_err(|error| failed(error.to_string()))
    })();
    files::discard_on_error(&temporary_png, drawn)?;
    files::commit(&temporary_png, &png)?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, figure.size()).into_drawing_area();
        figure.draw(&root).map_err(failed)?;
        root.present().map_err(|error| failed(error.to_string()))?;
    }
    files::write_atomic(&svg, text.as_bytes())?;
    Ok([png, svg])
}
