//! `plan.png|svg`: the optimized end-effector path beside the predictable one, from above and
//! from the side, with the objects and the goals the observer weighs.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::scene_view::object_colour;
use super::{FONT, Figure};
use crate::engine::Vec3;

/// Block edge length (m), as in the block-reach scene.
const BLOCK_SIZE_M: f64 = 0.05;

pub struct PlanView<'a> {
    pub optimized: &'a [Vec3],
    pub predictable: &'a [Vec3],
    /// The objects' centres, in the task's order.
    pub objects: &'a [Vec3],
    /// Index of the target block.
    pub target: usize,
    pub title: String,
}

impl Figure for PlanView<'_> {
    fn size(&self) -> (u32, u32) {
        (1400, 650)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let text = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(text)?;
        let root = root.titled(&self.title, (FONT, 26)).map_err(text)?;
        let panels = root.split_evenly((1, 2));
        for (panel, (vertical, name)) in
            panels.iter().zip([(1, "from above"), (2, "from the side")])
        {
            let all = || {
                self.optimized
                    .iter()
                    .chain(self.predictable)
                    .chain(self.objects.iter())
            };
            let range = |axis: usize| {
                let (lo, hi) = all().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
                    (lo.min(p[axis]), hi.max(p[axis]))
                });
                (lo - 0.06, hi + 0.06)
            };
            let (x, y) = (range(0), range(vertical));
            let mut chart = ChartBuilder::on(panel)
                .caption(name, (FONT, 20))
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(60)
                .build_cartesian_2d(x.0..x.1, y.0..y.1)
                .map_err(text)?;
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc(if vertical == 1 { "y (m)" } else { "z (m)" })
                .label_style((FONT, 15))
                .x_label_formatter(&super::tick_label)
                .y_label_formatter(&super::tick_label)
                .draw()
                .map_err(text)?;
            for (index, object) in self.objects.iter().enumerate() {
                let colour = object_colour(index);
                let half = BLOCK_SIZE_M / 2.0;
                let (cx, cy) = (object[0], object[vertical]);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(cx - half, cy - half), (cx + half, cy + half)],
                        colour
                            .mix(if index == self.target { 0.9 } else { 0.4 })
                            .filled(),
                    )))
                    .map_err(text)?;
            }
            let target_colour = object_colour(self.target);
            let project =
                |path: &[Vec3]| path.iter().map(|p| (p[0], p[vertical])).collect::<Vec<_>>();
            chart
                .draw_series(DashedLineSeries::new(
                    project(self.predictable),
                    8,
                    6,
                    BLACK.mix(0.6).stroke_width(2),
                ))
                .map_err(text)?
                .label("predictable (straight line)")
                .legend(|(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.6).stroke_width(2))
                });
            chart
                .draw_series(LineSeries::new(
                    project(self.optimized),
                    target_colour.stroke_width(3),
                ))
                .map_err(text)?
                .label("optimized for legibility")
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], target_colour.stroke_width(3))
                });
            chart
                .draw_series(
                    project(self.optimized)
                        .into_iter()
                        .map(|p| Circle::new(p, 3, target_colour.filled())),
                )
                .map_err(text)?;
            super::draw_legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
        }
        Ok(())
    }
}
