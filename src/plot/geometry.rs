//! Shapes drawn to scale: a MuJoCo geom's outline projected onto a view plane is the convex
//! hull of points sampled on its surface (box corners, capsule and sphere caps, cylinder rims),
//! so one code path draws every primitive at any orientation.

use crate::engine::{SceneGeometry, Vec3};

/// A view plane: which world axes become the figure's horizontal and vertical axes, and the
/// axis pointing toward the viewer (draw order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// x right, y up; seen from above.
    Top,
    /// x right, z up; seen from −y.
    Side,
}

impl View {
    /// (horizontal, vertical, depth toward the viewer) world axis indices.
    pub fn axes(self) -> (usize, usize, usize) {
        match self {
            View::Top => (0, 1, 2),
            View::Side => (0, 2, 1),
        }
    }

    /// Projects a world point onto the view plane.
    pub fn project(self, point: Vec3) -> (f64, f64) {
        let (h, v, _) = self.axes();
        (point[h], point[v])
    }

    /// How near the viewer a point is (larger is nearer).
    pub fn depth(self, point: Vec3) -> f64 {
        match self {
            View::Top => point[2],
            View::Side => -point[1],
        }
    }
}

const SAMPLES: usize = 24;

/// Points on the surface of `geometry` (world frame), enough for its projected outline.
/// Planes and unknown types give none.
pub fn surface_points(geometry: &SceneGeometry) -> Vec<Vec3> {
    let [a, b, c] = geometry.size;
    let local: Vec<Vec3> = match geometry.kind.as_str() {
        // Half-extents a, b, c.
        "box" => (0..8)
            .map(|corner| {
                let sign = |bit: usize| if corner >> bit & 1 == 1 { 1.0 } else { -1.0 };
                [sign(0) * a, sign(1) * b, sign(2) * c]
            })
            .collect(),
        // Radius a; capsule half-length b along local z.
        "sphere" => sphere(a, 0.0),
        "capsule" => sphere(a, b),
        // Radius a, half-height b: two rims.
        "cylinder" => circle(a)
            .flat_map(|(x, y)| [[x, y, b], [x, y, -b]])
            .collect(),
        _ => Vec::new(),
    };
    local
        .into_iter()
        .map(|point| world_from_geom(geometry, point))
        .collect()
}

/// Points on a sphere of `radius` (latitude rings), split into two caps centred at z = ±`half`.
fn sphere(radius: f64, half: f64) -> Vec<Vec3> {
    let mut points = Vec::new();
    for ring in 0..=SAMPLES / 2 {
        let polar = std::f64::consts::PI * ring as f64 / (SAMPLES / 2) as f64;
        let (sin, cos) = polar.sin_cos();
        let offset = if cos >= 0.0 { half } else { -half };
        points.extend(circle(radius * sin).map(|(x, y)| [x, y, radius * cos + offset]));
    }
    points
}

fn circle(radius: f64) -> impl Iterator<Item = (f64, f64)> {
    (0..SAMPLES).map(move |step| {
        let angle = std::f64::consts::TAU * step as f64 / SAMPLES as f64;
        (radius * angle.cos(), radius * angle.sin())
    })
}

fn world_from_geom(geometry: &SceneGeometry, local: Vec3) -> Vec3 {
    let r = &geometry.rotation;
    std::array::from_fn(|row| {
        geometry.position[row] + r[row][0] * local[0] + r[row][1] * local[1] + r[row][2] * local[2]
    })
}

/// The bounds of `points`, padded by 5 % of their larger extent, with equal scale on both
/// axes for a plot area of `width × height` pixels: ((x_min, x_max), (y_min, y_max)).
pub fn equal_aspect_bounds(
    points: impl Iterator<Item = (f64, f64)>,
    width: f64,
    height: f64,
) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1) = (f64::MAX, f64::MIN);
    let (mut y0, mut y1) = (f64::MAX, f64::MIN);
    for (x, y) in points {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let pad = 0.05 * (x1 - x0).max(y1 - y0);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let scale = ((x1 - x0 + 2.0 * pad) / width).max((y1 - y0 + 2.0 * pad) / height);
    let (half_w, half_h) = (scale * width / 2.0, scale * height / 2.0);
    ((cx - half_w, cx + half_w), (cy - half_h, cy + half_h))
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, without repeated endpoints.
pub fn convex_hull(mut points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(points.len() * 2);
    for pass in [points.clone(), points.into_iter().rev().collect()] {
        let start = hull.len();
        for point in pass {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], point) <= 0.0
            {
                hull.pop();
            }
            hull.push(point);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry(kind: &str, size: Vec3) -> SceneGeometry {
        SceneGeometry {
            name: "g".into(),
            kind: kind.into(),
            size,
            position: [1.0, 2.0, 3.0],
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            collides: true,
        }
    }

    fn area(polygon: &[(f64, f64)]) -> f64 {
        let n = polygon.len();
        (0..n)
            .map(|i| {
                let (a, b) = (polygon[i], polygon[(i + 1) % n]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn a_box_seen_from_above_is_its_rectangle() {
        let points = surface_points(&geometry("box", [0.3, 0.2, 0.1]));
        let hull = convex_hull(points.iter().map(|p| View::Top.project(*p)).collect());
        assert_eq!(hull.len(), 4);
        // 0.6 m × 0.4 m
        assert!((area(&hull) - 0.24).abs() < 1e-12);
    }

    #[test]
    fn a_capsule_seen_from_the_side_is_a_stadium() {
        // Radius 0.05, half-length 0.2 along z: a 0.1 × 0.4 rectangle plus a disc of radius 0.05.
        let points = surface_points(&geometry("capsule", [0.05, 0.2, 0.0]));
        let hull = convex_hull(points.iter().map(|p| View::Side.project(*p)).collect());
        let exact = 0.1 * 0.4 + std::f64::consts::PI * 0.05 * 0.05;
        // The sampled polygon is inscribed: slightly smaller, within 2 %.
        assert!(
            area(&hull) < exact && area(&hull) > 0.98 * exact,
            "{}",
            area(&hull)
        );
        let top = hull.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!((top - (3.0 + 0.25)).abs() < 1e-12);
    }
}
