//! A scene drawn to scale from above or from the side: every geom's projected outline, the
//! arm at the configuration the geometry was taken at, the task's objects each in its colour.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::geometry::{View, convex_hull, equal_aspect_bounds, surface_points};
use super::{FONT, Figure};
use crate::engine::SceneGeometry;

/// The colours of the scene's objects in every figure, by their index in the task's list
/// (block reach: its first block red, its second blue); more objects reuse them in turn.
const OBJECT_COLOURS: [RGBColor; 7] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];
/// Paths and shapes of no object of the task.
pub const NO_OBJECT: RGBColor = RGBColor(90, 90, 100);
const ARM: RGBColor = NO_OBJECT;
const TABLE: RGBColor = RGBColor(205, 180, 140);

/// The colour of the task's `index`-th object.
pub fn object_colour(index: usize) -> RGBColor {
    OBJECT_COLOURS[index % OBJECT_COLOURS.len()]
}

/// The colour of the object `name` names (an object's name, or a geom named after it), if it
/// is one of `objects`.
pub fn named_colour(objects: &[String], name: &str) -> Option<RGBColor> {
    objects
        .iter()
        .position(|object| object == name)
        .or_else(|| {
            objects
                .iter()
                .position(|object| name.contains(object.as_str()))
        })
        .map(object_colour)
}

/// One view of a scene.
pub struct SceneView<'a> {
    pub geometry: &'a [SceneGeometry],
    /// The task's objects, coloured by [`object_colour`].
    pub objects: &'a [String],
    pub view: View,
    pub title: String,
}

/// A shape's outline in the view plane, its fill colour and opacity.
type Outline = (Vec<(f64, f64)>, RGBColor, f64);

/// Outlines in the view plane, far to near.
fn outlines(geometry: &[SceneGeometry], objects: &[String], view: View) -> Vec<Outline> {
    let mut shapes: Vec<(f64, Outline)> = geometry
        .iter()
        .filter_map(|geom| {
            let points = surface_points(geom);
            if points.is_empty() {
                return None;
            }
            let depth = points
                .iter()
                .map(|p| view.depth(*p))
                .fold(f64::MIN, f64::max);
            let hull = convex_hull(points.iter().map(|p| view.project(*p)).collect());
            let (colour, opacity) = match geom.name.as_str() {
                name if named_colour(objects, name).is_some() => {
                    (named_colour(objects, name).expect("just found"), 1.0)
                }
                name if name.contains("table") => (TABLE, 1.0),
                _ if geom.collides => (ARM, 0.55),
                _ => (ARM, 0.25),
            };
            Some((depth, (hull, colour, opacity)))
        })
        .collect();
    shapes.sort_by(|a, b| a.0.total_cmp(&b.0));
    shapes.into_iter().map(|(_, outline)| outline).collect()
}

impl Figure for SceneView<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let text = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(text)?;
        let shapes = outlines(self.geometry, self.objects, self.view);
        // Plot area ≈ figure minus margins and label areas.
        let points = shapes.iter().flat_map(|(hull, _, _)| hull.iter().copied());
        let (x_range, y_range) = equal_aspect_bounds(points, 900.0 - 100.0, 700.0 - 100.0);
        let (h, v, _) = self.view.axes();
        let axis = ["x (m)", "y (m)", "z (m)"];
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(text)?;
        chart
            .configure_mesh()
            .x_desc(axis[h])
            .y_desc(axis[v])
            .label_style((FONT, 15))
            .x_label_formatter(&super::tick_label)
            .y_label_formatter(&super::tick_label)
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(text)?;
        for (hull, colour, opacity) in shapes {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    hull.clone(),
                    colour.mix(opacity).filled(),
                )))
                .map_err(text)?;
            let mut closed = hull.clone();
            closed.extend(hull.first().copied());
            chart
                .draw_series(std::iter::once(PathElement::new(
                    closed,
                    BLACK.mix(0.6).stroke_width(1),
                )))
                .map_err(text)?;
        }
        Ok(())
    }
}
