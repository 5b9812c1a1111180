//! Top-down previews: a height-map image (colour = height, walls grey, step edges dark,
//! centerline white, evaluation start and goal region marked) written as PNG.

use crate::piece::Surface;
use crate::terrain::Terrain;
use std::io::Write;

/// An RGB image, row-major from the top (+y) row, 3 bytes per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// RGB bytes.
    pub rgb: Vec<u8>,
}

/// Margin drawn around `bounds`, m.
const MARGIN_M: f32 = 0.5;

/// Colour stops (dark blue, teal, yellow-green, orange, dark red) for heights from the floor
/// to the highest tread.
const STOPS: [[f32; 3]; 5] = [
    [30.0, 40.0, 120.0],
    [30.0, 150.0, 160.0],
    [170.0, 210.0, 60.0],
    [245.0, 150.0, 40.0],
    [150.0, 20.0, 30.0],
];

fn colour(u: f32) -> [u8; 3] {
    let x = u.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (x as usize).min(STOPS.len() - 2);
    let f = x - i as f32;
    let c = |k: usize| (STOPS[i][k] * (1.0 - f) + STOPS[i + 1][k] * f) as u8;
    [c(0), c(1), c(2)]
}

/// Render `t` at `px_per_m` pixels per metre.
pub fn render(t: &Terrain, px_per_m: f32) -> Image {
    let x0 = t.bounds[0][0] - MARGIN_M;
    let y1 = t.bounds[1][1] + MARGIN_M;
    let width = ((t.bounds[1][0] - t.bounds[0][0] + 2.0 * MARGIN_M) * px_per_m).ceil() as u32;
    let height = ((t.bounds[1][1] - t.bounds[0][1] + 2.0 * MARGIN_M) * px_per_m).ceil() as u32;
    let to_world = |i: u32, j: u32| {
        (
            x0 + (i as f32 + 0.5) / px_per_m,
            y1 - (j as f32 + 0.5) / px_per_m,
        )
    };
    let to_px = |x: f32, y: f32| ((x - x0) * px_per_m, (y1 - y) * px_per_m);
    let span = (t.walkable_top_m() - t.floor_height_m).max(1e-3);
    let (w, h) = (width as usize, height as usize);
    let heights: Vec<f32> = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| {
            let (x, y) = to_world(i as u32, j as u32);
            t.height_at(x, y)
        })
        .collect();
    let mut rgb = vec![0u8; w * h * 3];
    for j in 0..h {
        for i in 0..w {
            let (x, y) = to_world(i as u32, j as u32);
            let z = heights[j * w + i];
            let wall = t
                .top_piece_at(x, y)
                .is_some_and(|k| t.pieces[k].surface == Surface::Wall);
            let mut c = if wall {
                [90, 90, 100]
            } else {
                colour((z - t.floor_height_m) / span)
            };
            let edge = (i + 1 < w && heights[j * w + i + 1] != z)
                || (j + 1 < h && heights[(j + 1) * w + i] != z);
            if edge {
                c = c.map(|v| v / 2);
            }
            rgb[(j * w + i) * 3..(j * w + i) * 3 + 3].copy_from_slice(&c);
        }
    }
    let mut img = Image { width, height, rgb };
    // Centerline, 2 px wide.
    let pts = t.centerline().points();
    for seg in pts.windows(2) {
        let (a, b) = (to_px(seg[0][0], seg[0][1]), to_px(seg[1][0], seg[1][1]));
        let n = ((b.0 - a.0).hypot(b.1 - a.1) * 2.0).ceil().max(1.0) as usize;
        for k in 0..=n {
            let f = k as f32 / n as f32;
            img.disc(
                a.0 + f * (b.0 - a.0),
                a.1 + f * (b.1 - a.1),
                1.0,
                [255, 255, 255],
            );
        }
    }
    // Evaluation start (black dot) and the centerline's end (white ring).
    let s = t.eval_start_centre();
    let p = to_px(s[0], s[1]);
    img.disc(p.0, p.1, 4.0, [0, 0, 0]);
    let e = pts[pts.len() - 1];
    let p = to_px(e[0], e[1]);
    img.disc(p.0, p.1, 5.0, [255, 255, 255]);
    img.disc(p.0, p.1, 3.0, [0, 0, 0]);
    img
}

impl Image {
    fn disc(&mut self, cx: f32, cy: f32, r: f32, c: [u8; 3]) {
        let (w, h) = (self.width as i64, self.height as i64);
        for j in (cy - r).floor() as i64..=(cy + r).ceil() as i64 {
            for i in (cx - r).floor() as i64..=(cx + r).ceil() as i64 {
                let (dx, dy) = (i as f32 + 0.5 - cx, j as f32 + 0.5 - cy);
                if (0..w).contains(&i) && (0..h).contains(&j) && dx * dx + dy * dy <= r * r {
                    let o = ((j * w + i) * 3) as usize;
                    self.rgb[o..o + 3].copy_from_slice(&c);
                }
            }
        }
    }

    /// Encode as PNG.
    pub fn write_png(&self, w: impl Write) -> Result<(), png::EncodingError> {
        let mut enc = png::Encoder::new(w, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Balanced);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&self.rgb)?;
        writer.finish()
    }
}
