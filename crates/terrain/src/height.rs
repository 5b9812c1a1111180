//! The exact height sampler: a uniform grid over the terrain whose cells know the surface that
//! covers them entirely (the fast path) and the few prisms whose edges cross them.
//!
//! A query is one cell lookup plus, in cells crossed by an edge, a half-plane test per
//! candidate edge. Nothing is rasterised, so risers stay exact: the answer is the top of the
//! highest prism whose closed footprint contains the point, which at a shared edge is the
//! higher of the two surfaces.

use crate::geom::Prism;

/// Cell side, m. Small enough that most cells lie inside one tread (0.3 m) and take the fast
/// path, large enough that the grid of a 10 m x 10 m terrain stays a few hundred KB.
const CELL_M: f32 = 0.05;

/// Cells are grown by this much when classified, m, so that a point that rounding puts in a
/// neighbouring cell is still covered by what the cell claims to be fully covered by.
const CELL_SLACK_M: f32 = 1e-4;

/// Bits of `Cell::span` holding the candidate count.
const LEN_BITS: u32 = 6;

/// 8 bytes, so a grid of a 10 m x 10 m terrain is ~320 KB.
#[derive(Clone, Copy, Debug)]
struct Cell {
    /// Height of the highest prism covering the whole cell (or the floor).
    base: f32,
    /// `start << LEN_BITS | len`: the cell's candidates are `cands[start..start + len]`,
    /// the prisms higher than `base` that only partly cover the cell, highest first.
    span: u32,
}

#[derive(Clone, Copy, Debug)]
struct Cand {
    top: f32,
    first_plane: u32,
    n_planes: u32,
}

/// Top-surface heights of a set of prisms over a rectangle; the floor outside it.
#[derive(Clone, Debug)]
pub(crate) struct HeightGrid {
    origin: [f32; 2],
    inv_cell: f32,
    nx: usize,
    extent: [f32; 2],
    floor: f32,
    cells: Vec<Cell>,
    cands: Vec<Cand>,
    planes: Vec<[f32; 3]>,
}

impl HeightGrid {
    /// Build over `bounds` (`[[xmin, ymin], [xmax, ymax]]`); every prism must lie inside it.
    pub fn new(prisms: &[Prism], bounds: [[f32; 2]; 2], floor: f32) -> HeightGrid {
        let origin = [bounds[0][0] - CELL_M, bounds[0][1] - CELL_M];
        let nx = (((bounds[1][0] - origin[0]) / CELL_M).ceil() as usize + 1).max(1);
        let ny = (((bounds[1][1] - origin[1]) / CELL_M).ceil() as usize + 1).max(1);
        let cell_lo = |i: usize, k: usize| origin[k] + i as f32 * CELL_M;

        let mut planes = Vec::new();
        let mut first = Vec::with_capacity(prisms.len());
        for p in prisms {
            first.push(planes.len() as u32);
            planes.extend(p.half_planes());
        }
        // Per cell: (top, prism index, fully covers).
        let mut hits: Vec<Vec<(f32, usize, bool)>> = vec![Vec::new(); nx * ny];
        for (pi, p) in prisms.iter().enumerate() {
            let hp = &planes[first[pi] as usize..first[pi] as usize + p.poly.len()];
            let b = p.bbox();
            let i0 = (((b[0][0] - origin[0]) / CELL_M).floor() as isize - 1).max(0) as usize;
            let j0 = (((b[0][1] - origin[1]) / CELL_M).floor() as isize - 1).max(0) as usize;
            let i1 = ((((b[1][0] - origin[0]) / CELL_M).ceil() as usize) + 1).min(nx - 1);
            let j1 = ((((b[1][1] - origin[1]) / CELL_M).ceil() as usize) + 1).min(ny - 1);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let lo = [cell_lo(i, 0) - CELL_SLACK_M, cell_lo(j, 1) - CELL_SLACK_M];
                    let hi = [
                        cell_lo(i + 1, 0) + CELL_SLACK_M,
                        cell_lo(j + 1, 1) + CELL_SLACK_M,
                    ];
                    if let Some(full) = classify(hp, b, lo, hi) {
                        hits[j * nx + i].push((p.z1, pi, full));
                    }
                }
            }
        }
        let mut cells = Vec::with_capacity(nx * ny);
        let mut cands = Vec::new();
        for h in &mut hits {
            let base = h.iter().filter(|c| c.2).map(|c| c.0).fold(floor, f32::max);
            h.retain(|c| !c.2 && c.0 > base);
            h.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            assert!(
                h.len() < 1 << LEN_BITS && cands.len() < 1 << (32 - LEN_BITS),
                "height grid cell overflow"
            );
            cells.push(Cell {
                base,
                span: (cands.len() as u32) << LEN_BITS | h.len() as u32,
            });
            cands.extend(h.iter().map(|&(top, pi, _)| Cand {
                top,
                first_plane: first[pi],
                n_planes: prisms[pi].poly.len() as u32,
            }));
        }
        HeightGrid {
            origin,
            inv_cell: 1.0 / CELL_M,
            nx,
            extent: [nx as f32, ny as f32],
            floor,
            cells,
            cands,
            planes,
        }
    }

    /// Top-surface height at `(x, y)`, m; the floor outside the grid (and for NaN input).
    #[inline]
    pub fn height_at(&self, x: f32, y: f32) -> f32 {
        let fx = (x - self.origin[0]) * self.inv_cell;
        let fy = (y - self.origin[1]) * self.inv_cell;
        if !(fx >= 0.0 && fy >= 0.0 && fx < self.extent[0] && fy < self.extent[1]) {
            return self.floor;
        }
        let cell = self.cells[fy as usize * self.nx + fx as usize];
        let start = (cell.span >> LEN_BITS) as usize;
        let len = (cell.span & ((1 << LEN_BITS) - 1)) as usize;
        for c in &self.cands[start..start + len] {
            let first = c.first_plane as usize;
            let planes = &self.planes[first..first + c.n_planes as usize];
            if planes.iter().all(|h| h[0] * x + h[1] * y <= h[2]) {
                return c.top;
            }
        }
        cell.base
    }

    /// Bytes held by the grid (for the benchmark table).
    pub fn memory_bytes(&self) -> usize {
        self.cells.len() * size_of::<Cell>()
            + self.cands.len() * size_of::<Cand>()
            + self.planes.len() * size_of::<[f32; 3]>()
    }
}

/// How a convex polygon (half-planes `hp`, bounding box `b`) meets the box `[lo, hi]`:
/// `None` if disjoint, `Some(true)` if it contains the whole box, `Some(false)` otherwise.
fn classify(hp: &[[f32; 3]], b: [[f32; 2]; 2], lo: [f32; 2], hi: [f32; 2]) -> Option<bool> {
    if b[1][0] < lo[0] || b[0][0] > hi[0] || b[1][1] < lo[1] || b[0][1] > hi[1] {
        return None;
    }
    let corners = [
        [lo[0], lo[1]],
        [hi[0], lo[1]],
        [hi[0], hi[1]],
        [lo[0], hi[1]],
    ];
    let mut all_inside = true;
    for h in hp {
        let inside = corners.map(|c| h[0] * c[0] + h[1] * c[1] <= h[2]);
        if inside.iter().all(|&i| !i) {
            // Separating axis: this edge has the whole box outside.
            return None;
        }
        all_inside &= inside.iter().all(|&i| i);
    }
    Some(all_inside)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::piece::Surface;

    #[test]
    fn steps_are_exact_on_both_sides_of_a_riser_and_higher_on_it() {
        let lo = Prism::aabb([0.0, 0.3], [-1.0, 1.0], [0.0, 0.1], Surface::Ground);
        let hi = Prism::aabb([0.3, 0.6], [-1.0, 1.0], [0.0, 0.2], Surface::Ground);
        let g = HeightGrid::new(&[lo, hi], [[0.0, -1.0], [0.6, 1.0]], 0.0);
        assert_eq!(g.height_at(0.3 - 1e-4, 0.2), 0.1);
        assert_eq!(g.height_at(0.3 + 1e-4, 0.2), 0.2);
        assert_eq!(g.height_at(0.3, 0.2), 0.2);
        assert_eq!(g.height_at(-1e-4, 0.0), 0.0);
        assert_eq!(g.height_at(0.0, 0.0), 0.1);
        assert_eq!(g.height_at(50.0, 0.0), 0.0);
        assert_eq!(g.height_at(f32::NAN, 0.0), 0.0);
    }

    #[test]
    fn a_slanted_box_is_found_in_the_cells_it_only_crosses() {
        let wall = Prism::rotated_box([0.0, 0.0], [0.5, 0.02], 0.4, [0.0, 1.0], Surface::Wall);
        let g = HeightGrid::new(std::slice::from_ref(&wall), [[-1.0, -1.0], [1.0, 1.0]], 0.0);
        let (s, c) = 0.4f32.sin_cos();
        for k in -9..=9 {
            let a = k as f32 * 0.05;
            assert_eq!(g.height_at(a * c, a * s), 1.0, "{a}");
            assert_eq!(g.height_at(a * c - 0.03 * s, a * s + 0.03 * c), 0.0, "{a}");
        }
    }
}
