//! `dataset.png|svg`: every demonstration's end-effector path seen from above, coloured by its
//! target, over the objects drawn to scale at their nominal poses (the paper's Fig. 4,
//! "dataset" panel).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::geometry::{View, convex_hull, equal_aspect_bounds, surface_points};
use super::scene_view::{NO_OBJECT, named_colour, object_colour};
use super::{FONT, Figure};
use crate::engine::{Demonstration, SceneGeometry};

const SIZE: (u32, u32) = (900, 800);

pub struct DatasetView<'a> {
    pub demos: &'a [Demonstration],
    /// The scene; the geoms of its objects are drawn.
    pub geometry: &'a [SceneGeometry],
    /// The task's objects (the demos' targets), coloured by `object_colour`.
    pub objects: &'a [String],
    pub title: String,
}

/// An axis label in metres, two decimals, without a minus sign on zero.
fn metres(value: &f64) -> String {
    let label = format!("{value:.2}");
    if label == "-0.00" {
        "0.00".into()
    } else {
        label
    }
}

impl Figure for DatasetView<'_> {
    fn size(&self) -> (u32, u32) {
        SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let text = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(text)?;
        let view = View::Top;
        let objects: Vec<(Vec<(f64, f64)>, RGBColor)> = self
            .geometry
            .iter()
            .filter_map(|geom| {
                let colour = named_colour(self.objects, &geom.name)?;
                let outline = surface_points(geom).into_iter().map(|p| view.project(p));
                Some((convex_hull(outline.collect()), colour))
            })
            .collect();
        let paths: Vec<(Vec<(f64, f64)>, RGBColor)> = self
            .demos
            .iter()
            .map(|demo| {
                let path = demo.ee_position.iter().map(|p| view.project(*p)).collect();
                (
                    path,
                    named_colour(self.objects, &demo.target).unwrap_or(NO_OBJECT),
                )
            })
            .collect();
        let points = objects
            .iter()
            .chain(&paths)
            .flat_map(|(points, _)| points.iter().copied());
        let (width, height) = (f64::from(SIZE.0) - 110.0, f64::from(SIZE.1) - 110.0);
        let (x_range, y_range) = equal_aspect_bounds(points, width, height);
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(text)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&metres)
            .y_label_formatter(&metres)
            .label_style((FONT, 15))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(text)?;
        for (outline, colour) in &objects {
            let mut closed = outline.clone();
            closed.extend(outline.first().copied());
            chart
                .draw_series([
                    Polygon::new(outline.clone(), colour.mix(0.8).filled()).into_dyn(),
                    PathElement::new(closed, BLACK.mix(0.6).stroke_width(1)).into_dyn(),
                ])
                .map_err(text)?;
        }
        for (path, colour) in &paths {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    path.clone(),
                    colour.mix(0.45).stroke_width(2),
                )))
                .map_err(text)?;
        }
        for (index, name) in self.objects.iter().enumerate() {
            let colour = object_colour(index);
            let count = self
                .demos
                .iter()
                .filter(|demo| demo.target == *name)
                .count();
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(text)?
                .label(format!(
                    "target {name} ({count} {})",
                    if count == 1 { "demo" } else { "demos" }
                ))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3))
                });
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }
}
