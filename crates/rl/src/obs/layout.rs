//! The observation vector's declared layout: named segments with sizes.

/// One named slice of the observation vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// Name, e.g. `"height_grid"`.
    pub name: &'static str,
    /// First index.
    pub offset: usize,
    /// Number of values.
    pub size: usize,
}

/// Number of points sampled around each foot.
pub const FOOT_RING_POINTS: usize = 8;
/// Height grid side (points).
pub const GRID_SIDE: usize = 21;

/// The paper's observation o = [v_b, w_b, g_b, theta, theta_dot, a_{t-1}, p_goal, h_foot, h_grid].
pub const SEGMENTS: [(&str, usize); 9] = [
    ("base_lin_vel", 3),
    ("base_ang_vel", 3),
    ("projected_gravity", 3),
    ("joint_pos", 12),
    ("joint_vel", 12),
    ("last_action", 12),
    ("goal", 3),
    ("foot_heights", 4 * FOOT_RING_POINTS),
    ("height_grid", GRID_SIDE * GRID_SIDE),
];

/// Length of the observation vector: the sum of the [`SEGMENTS`] sizes (521).
pub const OBS_DIM: usize = segment_end(SEGMENTS.len() - 1);

/// Index of the segment called `name` in [`SEGMENTS`]; a compile error when used in a constant
/// with a name the layout does not declare.
pub const fn segment_index(name: &str) -> usize {
    let mut i = 0;
    while i < SEGMENTS.len() {
        if const_str_eq(SEGMENTS[i].0, name) {
            return i;
        }
        i += 1;
    }
    panic!("no such observation segment");
}

/// One past the last index of segment `i` of [`SEGMENTS`].
pub const fn segment_end(i: usize) -> usize {
    let mut end = 0;
    let mut j = 0;
    while j <= i {
        end += SEGMENTS[j].1;
        j += 1;
    }
    end
}

const fn const_str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The resolved layout with offsets.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObsLayout {
    segments: Vec<Segment>,
}

impl Default for ObsLayout {
    fn default() -> Self {
        let mut offset = 0;
        let segments = SEGMENTS
            .iter()
            .map(|&(name, size)| {
                let s = Segment { name, offset, size };
                offset += size;
                s
            })
            .collect();
        ObsLayout { segments }
    }
}

impl ObsLayout {
    /// All segments in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Total number of values (521 for the paper's layout).
    pub fn dim(&self) -> usize {
        self.segments.last().map(|s| s.offset + s.size).unwrap_or(0)
    }

    /// The segment called `name`.
    pub fn get(&self, name: &str) -> Option<Segment> {
        self.segments.iter().copied().find(|s| s.name == name)
    }

    /// Number of values before the height grid: the proprioceptive group (80).
    pub fn proprio_dim(&self) -> usize {
        self.get("height_grid")
            .map(|s| s.offset)
            .unwrap_or(self.dim())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_layout_has_521_values_with_grid_last() {
        let l = ObsLayout::default();
        assert_eq!(l.dim(), 521);
        assert_eq!(l.proprio_dim(), 80);
        let offsets: Vec<(&str, usize, usize)> = l
            .segments()
            .iter()
            .map(|s| (s.name, s.offset, s.size))
            .collect();
        assert_eq!(
            offsets,
            vec![
                ("base_lin_vel", 0, 3),
                ("base_ang_vel", 3, 3),
                ("projected_gravity", 6, 3),
                ("joint_pos", 9, 12),
                ("joint_vel", 21, 12),
                ("last_action", 33, 12),
                ("goal", 45, 3),
                ("foot_heights", 48, 32),
                ("height_grid", 80, 441),
            ]
        );
    }
}
