//! Histograms on shared bins, one panel per sample, stacked top to bottom
//! (`learned_vs_optimized.png|svg`: each learned arm's distances to the oracle's plan).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT, Figure};

/// One sample and how to draw it.
pub struct HistogramPanel {
    pub title: String,
    pub colour: RGBColor,
    pub values: Vec<f64>,
}

pub struct HistogramView {
    pub panels: Vec<HistogramPanel>,
    /// Number of equal bins from 0 to just past the largest value of any panel.
    pub bins: usize,
    pub x_desc: String,
    pub title: String,
}

const PANEL_HEIGHT: u32 = 300;

/// Counts of `values` in the bins [edge_k, edge_{k+1}) of `edges` (k + 1 edges, increasing),
/// the last bin closed; values outside the edges are not counted.
pub fn bin_counts(values: &[f64], edges: &[f64]) -> Vec<usize> {
    let mut counts = vec![0; edges.len().saturating_sub(1)];
    let Some(&last) = edges.last() else {
        return counts;
    };
    for &value in values {
        let bin = edges[1..].iter().position(|&edge| value < edge);
        match bin {
            Some(bin) if value >= edges[0] => counts[bin] += 1,
            None if value == last => *counts.last_mut().expect("a closed edge has a bin") += 1,
            _ => {}
        }
    }
    counts
}

impl Figure for HistogramView {
    fn size(&self) -> (u32, u32) {
        (1000, PANEL_HEIGHT * self.panels.len().max(1) as u32 + 50)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let text = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(text)?;
        let root = root.titled(&self.title, (FONT, 26)).map_err(text)?;
        let bins = self.bins.max(1);
        let largest = self
            .panels
            .iter()
            .flat_map(|panel| &panel.values)
            .copied()
            .fold(0.0f64, f64::max);
        let top = if largest > 0.0 { 1.05 * largest } else { 1.0 };
        let edges: Vec<f64> = (0..=bins).map(|k| top * k as f64 / bins as f64).collect();
        let counts: Vec<Vec<usize>> = self
            .panels
            .iter()
            .map(|panel| bin_counts(&panel.values, &edges))
            .collect();
        let highest = counts.iter().flatten().copied().max().unwrap_or(0).max(1);
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        for ((area, panel), counts) in areas.iter().zip(&self.panels).zip(&counts) {
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT, 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d(0.0..top, 0..highest + 1)
                .map_err(text)?;
            chart
                .configure_mesh()
                .x_desc(&self.x_desc)
                .y_desc("rollouts")
                .label_style((FONT, 14))
                .x_label_formatter(&|x| format!("{x:.1}"))
                .draw()
                .map_err(text)?;
            let bars = counts.iter().enumerate().filter(|(_, count)| **count > 0);
            chart
                .draw_series(bars.map(|(bin, count)| {
                    Rectangle::new(
                        [(edges[bin], 0), (edges[bin + 1], *count)],
                        panel.colour.mix(0.75).filled(),
                    )
                }))
                .map_err(text)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_half_open_but_the_last() {
        let edges = [0.0, 1.0, 2.0, 3.0];
        let values = [0.0, 0.5, 1.0, 2.999, 3.0, 3.5, -0.1];
        assert_eq!(bin_counts(&values, &edges), vec![2, 1, 2]);
        assert_eq!(bin_counts(&values, &[]), Vec::<usize>::new());
    }
}
