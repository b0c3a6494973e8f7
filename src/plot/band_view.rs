//! Lines with a shaded band, several series on one chart (`observer.png|svg`: the observer's
//! P(g* | ξ_{0→t}) per arm, mean and interquartile range).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT, Figure};

/// One series: a centre line over `x` and a band [lower, upper] at the same points.
pub struct BandSeries {
    pub label: String,
    pub colour: RGBColor,
    pub x: Vec<f64>,
    pub centre: Vec<f64>,
    pub band: Vec<[f64; 2]>,
}

pub struct BandView {
    pub series: Vec<BandSeries>,
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// Where the legend goes (out of the lines' way).
    pub legend: SeriesLabelPosition,
    /// Tick labels of each axis.
    pub x_ticks: fn(&f64) -> String,
    pub y_ticks: fn(&f64) -> String,
}

impl Figure for BandView {
    fn size(&self) -> (u32, u32) {
        (1000, 650)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let text = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(text)?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(
                self.x_range.0..self.x_range.1,
                self.y_range.0..self.y_range.1,
            )
            .map_err(text)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_desc)
            .y_desc(&self.y_desc)
            .label_style((FONT, 15))
            .x_label_formatter(&self.x_ticks)
            .y_label_formatter(&self.y_ticks)
            .draw()
            .map_err(text)?;
        for series in &self.series {
            // The band as one polygon: along the upper edge, back along the lower one.
            let upper = series
                .x
                .iter()
                .zip(&series.band)
                .map(|(x, [_, hi])| (*x, *hi));
            let lower = series
                .x
                .iter()
                .zip(&series.band)
                .map(|(x, [lo, _])| (*x, *lo));
            let outline: Vec<(f64, f64)> = upper.chain(lower.rev()).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    outline,
                    series.colour.mix(0.18).filled(),
                )))
                .map_err(text)?;
        }
        for series in &self.series {
            let colour = series.colour;
            chart
                .draw_series(LineSeries::new(
                    series.x.iter().copied().zip(series.centre.iter().copied()),
                    colour.stroke_width(3),
                ))
                .map_err(text)?
                .label(&series.label)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3))
                });
        }
        super::draw_legend(&mut chart, self.legend.clone())?;
        Ok(())
    }
}
