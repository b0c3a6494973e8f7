//! `rollouts.png|svg`: end-effector paths seen from above, one panel per arm and one for the
//! dataset (the paper's Fig. 4), on shared axes, the objects drawn, every path coloured by its
//! target, and the oracle's planned paths dashed over every panel.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::geometry::equal_aspect_bounds;
use super::scene_view::{NO_OBJECT, named_colour, object_colour};
use super::{FONT, Figure};
use crate::engine::Vec3;

/// Block edge length (m), as in the block-reach scene.
const BLOCK_SIZE_M: f64 = 0.05;
/// Pixel size of one panel.
const PANEL: (u32, u32) = (520, 480);
/// Panels per row.
const COLUMNS: usize = 3;
/// The overlaid plan: dark, so it reads over either target's colour.
const PLAN: RGBColor = RGBColor(20, 20, 20);

/// The colour of the paths reaching for the object named `target`, one of `objects`.
pub fn target_colour(objects: &[String], target: &str) -> RGBColor {
    named_colour(objects, target).unwrap_or(NO_OBJECT)
}

/// One panel: its title and its paths (T × 3 each) with their colours.
pub struct PathPanel<'a> {
    pub title: String,
    pub paths: Vec<(&'a [Vec3], RGBColor)>,
}

pub struct RolloutsView<'a> {
    pub panels: Vec<PathPanel<'a>>,
    /// The objects' centres, in the task's order (coloured by `object_colour`).
    pub objects: &'a [Vec3],
    /// Drawn dashed on every panel (the oracle's plan per target), with their colours.
    pub overlays: Vec<(&'a [Vec3], RGBColor)>,
    pub title: String,
}

impl RolloutsView<'_> {
    fn grid(&self) -> (usize, usize) {
        let columns = self.panels.len().clamp(1, COLUMNS);
        (self.panels.len().div_ceil(columns).max(1), columns)
    }
}

impl Figure for RolloutsView<'_> {
    fn size(&self) -> (u32, u32) {
        let (rows, columns) = self.grid();
        (PANEL.0 * columns as u32, PANEL.1 * rows as u32 + 50)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let text = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(text)?;
        let root = root.titled(&self.title, (FONT, 26)).map_err(text)?;
        let half = BLOCK_SIZE_M / 2.0;
        let corners = self
            .objects
            .iter()
            .flat_map(|b| [(b[0] - half, b[1] - half), (b[0] + half, b[1] + half)]);
        let points = self
            .panels
            .iter()
            .flat_map(|panel| &panel.paths)
            .chain(&self.overlays)
            .flat_map(|(path, _)| path.iter().map(|p| (p[0], p[1])))
            .chain(corners);
        // Plot area ≈ panel minus margins and label areas.
        let (width, height) = (f64::from(PANEL.0) - 100.0, f64::from(PANEL.1) - 110.0);
        let (x_range, y_range) = equal_aspect_bounds(points, width, height);
        for (area, panel) in root.split_evenly(self.grid()).iter().zip(&self.panels) {
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT, 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
                .map_err(text)?;
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .label_style((FONT, 14))
                .x_label_formatter(&super::tick_label)
                .y_label_formatter(&super::tick_label)
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(text)?;
            for (index, object) in self.objects.iter().enumerate() {
                let colour = object_colour(index);
                let (x, y) = (object[0], object[1]);
                let square = [(x - half, y - half), (x + half, y + half)];
                chart
                    .draw_series([
                        Rectangle::new(square, colour.mix(0.8).filled()),
                        Rectangle::new(square, BLACK.mix(0.6).stroke_width(1)),
                    ])
                    .map_err(text)?;
            }
            for (path, colour) in &panel.paths {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        path.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                        colour.mix(0.4).stroke_width(2),
                    )))
                    .map_err(text)?;
            }
            for (path, colour) in &self.overlays {
                let points = path.iter().map(|p| (p[0], p[1]));
                chart
                    .draw_series(DashedLineSeries::new(
                        points.clone(),
                        9,
                        6,
                        PLAN.stroke_width(4),
                    ))
                    .map_err(text)?;
                chart
                    .draw_series(DashedLineSeries::new(points, 9, 6, colour.stroke_width(2)))
                    .map_err(text)?;
            }
        }
        Ok(())
    }
}
