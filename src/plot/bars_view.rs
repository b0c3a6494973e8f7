//! Bar charts with interval whiskers, one panel per quantity, the bars in the given order and
//! an optional horizontal reference line (`legibility_success.png|svg`).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT, Figure};

/// One bar: its label, height, optional [lo, hi] whisker and colour.
pub struct Bar {
    pub label: String,
    pub value: f64,
    pub interval: Option<[f64; 2]>,
    pub colour: RGBColor,
}

/// One quantity over the bars.
pub struct BarPanel {
    pub title: String,
    pub y_desc: String,
    pub bars: Vec<Bar>,
    /// A dashed horizontal line: (height, legend label).
    pub reference: Option<(f64, String)>,
}

/// Panels stacked top to bottom.
pub struct BarsView {
    pub panels: Vec<BarPanel>,
    pub title: String,
}

/// Gap (px) between a bar and the edges of its slot; half-width (px) of a whisker's caps.
const BAR_MARGIN_PX: u32 = 30;
const CAP_PX: i32 = 10;
const PANEL_HEIGHT: u32 = 420;

/// The right edge of bar `slot`: the next segment's start, or the axis end after the last.
fn segment_end(slot_indices: &[usize], slot: usize) -> SegmentValue<&usize> {
    slot_indices
        .get(slot + 1)
        .map_or(SegmentValue::Last, SegmentValue::Exact)
}

impl Figure for BarsView {
    fn size(&self) -> (u32, u32) {
        (1000, PANEL_HEIGHT * self.panels.len().max(1) as u32 + 50)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let text = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(text)?;
        let root = root.titled(&self.title, (FONT, 26)).map_err(text)?;
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(&self.panels) {
            let slots = panel.bars.len().max(1);
            // y from 0 (or below, for negative values) to 10% above the highest mark.
            let marks = panel.bars.iter().flat_map(|bar| {
                std::iter::once(bar.value).chain(bar.interval.into_iter().flatten())
            });
            let marks = marks.chain(panel.reference.iter().map(|(height, _)| *height));
            let (low, high) = marks.fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
            let high = if high > low { high } else { low + 1.0 };
            let pad = 0.1 * (high - low);
            let y_range = (if low < 0.0 { low - pad } else { 0.0 })..high + pad;
            // One segment per bar (a slice is a discrete axis of exactly its length).
            let slot_indices: Vec<usize> = (0..slots).collect();
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT, 20))
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(slot_indices.as_slice().into_segmented(), y_range)
                .map_err(text)?;
            let label_of = |x: &SegmentValue<&usize>| match x {
                SegmentValue::CenterOf(slot) => panel
                    .bars
                    .get(**slot)
                    .map_or(String::new(), |bar| bar.label.clone()),
                _ => String::new(),
            };
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(slots)
                .y_desc(&panel.y_desc)
                .label_style((FONT, 15))
                .x_label_formatter(&label_of)
                .y_label_formatter(&|y| {
                    if high - low > 10.0 {
                        format!("{y:.0}")
                    } else {
                        super::tick_label(y)
                    }
                })
                .draw()
                .map_err(text)?;
            for (slot, bar) in panel.bars.iter().enumerate() {
                let mut rectangle = Rectangle::new(
                    [
                        (SegmentValue::Exact(&slot_indices[slot]), 0.0),
                        (segment_end(&slot_indices, slot), bar.value),
                    ],
                    bar.colour.mix(0.8).filled(),
                );
                rectangle.set_margin(0, 0, BAR_MARGIN_PX, BAR_MARGIN_PX);
                chart
                    .draw_series(std::iter::once(rectangle))
                    .map_err(text)?;
                if let Some([lo, hi]) = bar.interval {
                    let centre = || SegmentValue::CenterOf(&slot_indices[slot]);
                    // Caps: horizontal ticks, offset in pixels from the whisker's ends.
                    let cap = |y: f64| {
                        EmptyElement::at((centre(), y))
                            + PathElement::new([(-CAP_PX, 0), (CAP_PX, 0)], BLACK.stroke_width(2))
                    };
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            [(centre(), lo), (centre(), hi)],
                            BLACK.stroke_width(2),
                        )))
                        .map_err(text)?;
                    chart.draw_series([cap(lo), cap(hi)]).map_err(text)?;
                }
            }
            if let Some((height, label)) = &panel.reference {
                chart
                    .draw_series(DashedLineSeries::new(
                        [
                            (SegmentValue::Exact(&slot_indices[0]), *height),
                            (SegmentValue::Last, *height),
                        ],
                        10,
                        6,
                        BLACK.mix(0.7).stroke_width(2),
                    ))
                    .map_err(text)?
                    .label(label)
                    .legend(|(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.7).stroke_width(2))
                    });
                super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
            }
        }
        Ok(())
    }
}
