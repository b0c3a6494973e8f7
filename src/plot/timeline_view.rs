//! Which object each kitchen rollout did when (`kitchen_timeline_<difficulty>.png|svg`): one
//! panel per arm, one row per rollout, a mark at each object's first completion (control
//! step), coloured by object; o* drawn as a large ringed disc, o⁻ as a large cross, so that a
//! legible rollout shows o*'s disc first in its row; Eq. 9's t_max dashed.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT, Figure};

/// One rollout: each object's first completion (sequence order; `None`: never).
pub struct TimelineRow {
    pub completions: Vec<Option<usize>>,
}

/// One arm's rollouts.
pub struct TimelinePanel {
    pub title: String,
    pub rows: Vec<TimelineRow>,
}

pub struct TimelineView {
    pub title: String,
    pub panels: Vec<TimelinePanel>,
    /// The objects, in sequence order, with their colours.
    pub objects: Vec<(String, RGBColor)>,
    /// Indices of o* and o⁻ in `objects` (none: no object is drawn apart, as for demos).
    pub o_star: Option<usize>,
    pub o_minus: Option<usize>,
    /// The x axis' end (control steps): the episode's length.
    pub steps: usize,
    /// What a row is (`rollout`, `demo`): the y axis' name.
    pub row_name: &'static str,
    /// Drawn dashed: Eq. 9's t_max (o* done at or after it scores 0), or for demos the episode's
    /// limit.
    pub t_max: usize,
}

/// A panel's height besides its rows, and each row's (px).
const PANEL_MARGIN_PX: u32 = 110;
const ROW_PX: u32 = 9;

impl TimelineView {
    fn panel_height(&self) -> u32 {
        let rows = self.panels.iter().map(|p| p.rows.len()).max().unwrap_or(1);
        PANEL_MARGIN_PX + ROW_PX * rows.max(1) as u32
    }
}

impl Figure for TimelineView {
    fn size(&self) -> (u32, u32) {
        (
            1100,
            self.panel_height() * self.panels.len().max(1) as u32 + 60,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let text = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(text)?;
        let root = root.titled(&self.title, (FONT, 24)).map_err(text)?;
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        for (panel_index, (area, panel)) in areas.iter().zip(&self.panels).enumerate() {
            let rows = panel.rows.len().max(1) as f64;
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT, 17))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..self.steps as f64, -0.5..rows - 0.5)
                .map_err(text)?;
            chart
                .configure_mesh()
                .x_desc("control step of the first completion")
                .y_desc(self.row_name)
                .label_style((FONT, 13))
                .y_labels(panel.rows.len().clamp(1, 11))
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_label_formatter(&|y| format!("{y:.0}"))
                .draw()
                .map_err(text)?;
            let t_max = self.t_max as f64;
            chart
                .draw_series(DashedLineSeries::new(
                    [(t_max, -0.5), (t_max, rows - 0.5)],
                    6,
                    4,
                    BLACK.mix(0.6).stroke_width(2),
                ))
                .map_err(text)?;
            for (row_index, row) in panel.rows.iter().enumerate() {
                let y = row_index as f64;
                for (object, step) in row.completions.iter().enumerate() {
                    let Some(step) = *step else { continue };
                    let colour = self.objects[object].1;
                    let at = (step as f64, y);
                    if Some(object) == self.o_star {
                        chart
                            .draw_series([
                                Circle::new(at, 5, colour.filled()),
                                Circle::new(at, 5, BLACK.stroke_width(2)),
                            ])
                            .map_err(text)?;
                    } else if Some(object) == self.o_minus {
                        chart
                            .draw_series([Cross::new(at, 5, colour.stroke_width(3))])
                            .map_err(text)?;
                    } else {
                        chart
                            .draw_series([Circle::new(at, 3, colour.filled())])
                            .map_err(text)?;
                    }
                }
            }
            if panel_index == 0 {
                for (index, (name, colour)) in self.objects.iter().enumerate() {
                    let colour = *colour;
                    let label = match index {
                        i if Some(i) == self.o_star => format!("{name} (o*)"),
                        i if Some(i) == self.o_minus => format!("{name} (o⁻)"),
                        _ => name.clone(),
                    };
                    chart
                        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                        .map_err(text)?
                        .label(label)
                        .legend(move |(x, y)| Circle::new((x + 8, y), 5, colour.filled()));
                }
                super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
            }
        }
        Ok(())
    }
}
