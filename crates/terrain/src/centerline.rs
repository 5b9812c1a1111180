//! The stair centerline: a polyline through the middle of the stairs from the bottom approach
//! to the top, with horizontal arc length, for the centering and path rewards.

use serde::Serialize;

/// A polyline in the horizontal plane with the surface height along it.
///
/// Arc length `s` is measured in xy (the distance a robot walks on the map, risers count
/// nothing), from 0 at the first point. Each point's z is the height of the surface under the
/// segment that starts there (a point sits on each riser the line crosses), so `point_at`
/// gives exact tread heights: the centerline is a staircase profile, not a pitch line.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Centerline {
    points: Vec<[f32; 3]>,
    s: Vec<f32>,
}

/// Where a point lies relative to the centerline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Horizontal distance to the nearest point of the centerline, m (`d_center`).
    pub distance: f32,
    /// Arc length of that nearest point, m, in `[0, length]`.
    pub s: f32,
}

impl Centerline {
    /// A centerline through `points` (at least two; consecutive duplicates are dropped).
    pub(crate) fn new(points: Vec<[f32; 3]>) -> Centerline {
        let mut pts: Vec<[f32; 3]> = Vec::with_capacity(points.len());
        for p in points {
            match pts.last_mut() {
                // A repeated xy only updates the height of the segment that starts there.
                Some(q) if q[0] == p[0] && q[1] == p[1] => q[2] = p[2],
                _ => pts.push(p),
            }
        }
        assert!(pts.len() >= 2, "a centerline needs two distinct points");
        // The end point starts no segment: it carries the height of the last one.
        let n = pts.len();
        pts[n - 1][2] = pts[n - 2][2];
        let mut s = Vec::with_capacity(pts.len());
        let mut acc = 0.0f32;
        s.push(0.0);
        for w in pts.windows(2) {
            acc += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            s.push(acc);
        }
        Centerline { points: pts, s }
    }

    /// The mirror image across the x axis (`y -> -y`).
    pub(crate) fn mirror_y(&self) -> Centerline {
        Centerline {
            points: self.points.iter().map(|p| [p[0], -p[1], p[2]]).collect(),
            s: self.s.clone(),
        }
    }

    /// Total arc length, m.
    pub fn length(&self) -> f32 {
        *self.s.last().expect("non-empty")
    }

    /// The polyline's points `[x, y, z]`, m (z: surface height from there on).
    pub fn points(&self) -> &[[f32; 3]] {
        &self.points
    }

    /// Arc length of each point, m (same length as `points`, strictly increasing).
    pub fn arc_lengths(&self) -> &[f32] {
        &self.s
    }

    /// Arc lengths where the surface height changes (the risers the line crosses), m.
    pub fn step_positions(&self) -> Vec<f32> {
        (1..self.points.len())
            .filter(|&i| self.points[i][2] != self.points[i - 1][2])
            .map(|i| self.s[i])
            .collect()
    }

    /// The segment holding arc length `s` (clamped to the line).
    fn segment(&self, s: f32) -> usize {
        self.s
            .partition_point(|&si| si <= s)
            .clamp(1, self.s.len() - 1)
            - 1
    }

    /// Nearest point of the centerline to `(x, y)`: distance and arc length.
    pub fn project(&self, x: f32, y: f32) -> Projection {
        let mut best = (f32::INFINITY, 0.0f32);
        for i in 0..self.points.len() - 1 {
            let (p, q) = (self.points[i], self.points[i + 1]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let len2 = dx * dx + dy * dy;
            let t = (((x - p[0]) * dx + (y - p[1]) * dy) / len2).clamp(0.0, 1.0);
            let (ex, ey) = (p[0] + t * dx - x, p[1] + t * dy - y);
            let d2 = ex * ex + ey * ey;
            if d2 < best.0 {
                best = (d2, self.s[i] + t * (self.s[i + 1] - self.s[i]));
            }
        }
        Projection {
            distance: best.0.sqrt(),
            s: best.1,
        }
    }

    /// The point at arc length `s` (clamped to `[0, length]`): xy on the polyline, z the height
    /// of the surface there (at a riser: the segment after it).
    pub fn point_at(&self, s: f32) -> [f32; 3] {
        let s = s.clamp(0.0, self.length());
        let i = self.segment(s);
        let (p, q) = (self.points[i], self.points[i + 1]);
        let t = (s - self.s[i]) / (self.s[i + 1] - self.s[i]);
        [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2]]
    }

    /// Direction of travel (upstairs) at arc length `s`, rad from +x, counter-clockwise.
    pub fn yaw_at(&self, s: f32) -> f32 {
        let i = self.segment(s.clamp(0.0, self.length()));
        let (p, q) = (self.points[i], self.points[i + 1]);
        (q[1] - p[1]).atan2(q[0] - p[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn l_line() -> Centerline {
        Centerline::new(vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.1],
            [1.0, 0.0, 0.2],
            [1.0, 2.0, 0.3],
        ])
    }

    #[test]
    fn arc_length_is_horizontal_and_duplicates_merge() {
        let c = l_line();
        assert_eq!(c.points().len(), 3);
        assert_eq!(c.arc_lengths(), &[0.0, 1.0, 3.0]);
        assert_eq!(c.step_positions(), vec![1.0]);
        assert_eq!(c.points()[2], [1.0, 2.0, 0.2]);
    }

    #[test]
    fn project_point_and_yaw_agree() {
        let c = l_line();
        let p = c.project(1.5, 1.0);
        assert!(
            (p.distance - 0.5).abs() < 1e-6 && (p.s - 2.0).abs() < 1e-6,
            "{p:?}"
        );
        assert_eq!(c.point_at(2.0), [1.0, 1.0, 0.2]);
        assert_eq!(c.point_at(0.5), [0.5, 0.0, 0.0]);
        assert!((c.yaw_at(2.0) - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
        assert_eq!(c.yaw_at(0.2), 0.0);
        let before = c.project(-1.0, 0.0);
        assert_eq!((before.distance, before.s), (1.0, 0.0));
        assert_eq!(c.point_at(99.0), [1.0, 2.0, 0.2]);
    }
}
