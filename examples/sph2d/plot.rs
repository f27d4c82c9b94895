//! Minimal PNG plotting: an RGB raster, a colour map, a 3×5 bitmap font, particle snapshots
//! with a colour bar, and line plots with axes. Self-contained, so no system fonts are needed.

use std::io::BufWriter;
use std::path::Path;

pub struct Canvas {
    pub w: usize,
    pub h: usize,
    px: Vec<[u8; 3]>,
}

const WHITE: [u8; 3] = [255, 255, 255];
pub const BLACK: [u8; 3] = [0, 0, 0];
const GREY: [u8; 3] = [200, 200, 200];

/// A perceptually ordered map (viridis control points, linearly interpolated), t ∈ [0, 1].
pub fn colormap(t: f64) -> [u8; 3] {
    const P: [[f64; 3]; 6] = [
        [68.0, 1.0, 84.0],
        [65.0, 68.0, 135.0],
        [42.0, 120.0, 142.0],
        [34.0, 168.0, 132.0],
        [122.0, 209.0, 81.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * (P.len() - 1) as f64;
    let k = (t.floor() as usize).min(P.len() - 2);
    let f = t - k as f64;
    let c = |i: usize| (P[k][i] + f * (P[k + 1][i] - P[k][i])).round() as u8;
    [c(0), c(1), c(2)]
}

/// 3×5 glyphs, rows top to bottom, bit 2 = left column.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 2, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        '-' => [0, 0, 7, 0, 0],
        '+' => [0, 2, 7, 2, 0],
        '=' => [0, 7, 0, 7, 0],
        '/' => [1, 1, 2, 4, 4],
        '(' => [1, 2, 2, 2, 1],
        ')' => [4, 2, 2, 2, 4],
        '|' => [2, 2, 2, 2, 2],
        ':' => [0, 2, 0, 2, 0],
        ',' => [0, 0, 0, 2, 4],
        'a' => [0, 7, 1, 7, 7],
        'b' => [4, 4, 7, 5, 7],
        'c' => [0, 7, 4, 4, 7],
        'd' => [1, 1, 7, 5, 7],
        'e' => [7, 5, 7, 4, 7],
        'f' => [3, 4, 7, 4, 4],
        'g' => [7, 5, 7, 1, 7],
        'h' => [4, 4, 7, 5, 5],
        'i' => [2, 0, 2, 2, 2],
        'j' => [1, 0, 1, 5, 7],
        'k' => [4, 5, 6, 5, 5],
        'l' => [6, 2, 2, 2, 7],
        'm' => [0, 7, 7, 5, 5],
        'n' => [0, 6, 5, 5, 5],
        'o' => [0, 7, 5, 5, 7],
        'p' => [7, 5, 7, 4, 4],
        'q' => [7, 5, 7, 1, 1],
        'r' => [0, 7, 4, 4, 4],
        's' => [7, 4, 7, 1, 7],
        't' => [4, 7, 4, 4, 7],
        'u' => [0, 5, 5, 5, 7],
        'v' => [0, 5, 5, 5, 2],
        'w' => [0, 5, 5, 7, 7],
        'x' => [0, 5, 2, 2, 5],
        'y' => [5, 5, 7, 1, 7],
        'z' => [7, 1, 2, 4, 7],
        'E' => [7, 4, 7, 4, 7],
        'K' => [5, 5, 6, 5, 5],
        'L' => [4, 4, 4, 4, 7],
        'N' => [7, 5, 5, 5, 5],
        'R' => [7, 5, 7, 6, 5],
        'T' => [7, 2, 2, 2, 2],
        _ => [0, 0, 0, 0, 0],
    }
}

impl Canvas {
    pub fn new(w: usize, h: usize) -> Canvas {
        Canvas {
            w,
            h,
            px: vec![WHITE; w * h],
        }
    }

    pub fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = c;
        }
    }

    pub fn disc(&mut self, cx: f64, cy: f64, r: f64, c: [u8; 3]) {
        let ri = r.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if (dx * dx + dy * dy) as f64 <= r * r {
                    self.set(cx.round() as i64 + dx, cy.round() as i64 + dy, c);
                }
            }
        }
    }

    pub fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
        for y in y0.min(y1)..=y0.max(y1) {
            for x in x0.min(x1)..=x0.max(x1) {
                self.set(x, y, c);
            }
        }
    }

    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: [u8; 3]) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            self.set(
                (x0 + t * (x1 - x0)).round() as i64,
                (y0 + t * (y1 - y0)).round() as i64,
                c,
            );
        }
    }

    /// Text at scale `s` (glyph cell 4s × 6s), top-left corner at (x, y).
    pub fn text(&mut self, x: i64, y: i64, s: i64, text: &str, c: [u8; 3]) {
        for (k, ch) in text.chars().enumerate() {
            // One case: the 3×5 font has lower-case letters only.
            let g = glyph(ch.to_ascii_lowercase());
            for (row, bits) in g.iter().enumerate() {
                for col in 0..3 {
                    if bits & (4 >> col) != 0 {
                        let (gx, gy) = (x + (4 * k as i64 + col) * s, y + row as i64 * s);
                        self.rect(gx, gy, gx + s - 1, gy + s - 1, c);
                    }
                }
            }
        }
    }

    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let file = std::fs::File::create(path)?;
        let mut enc = png::Encoder::new(BufWriter::new(file), self.w as u32, self.h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        let data: Vec<u8> = self.px.iter().flatten().copied().collect();
        writer
            .write_image_data(&data)
            .map_err(std::io::Error::other)?;
        Ok(())
    }
}

/// Compact number label (3 significant digits).
pub fn label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.2e}")
    }
}

/// Particles at `pos` (in the box `lo..hi`) coloured by `value`, with a colour bar and title.
pub fn snapshot(
    path: &Path,
    pos: &[[f64; 2]],
    value: &[f64],
    walls: &[bool],
    lo: [f64; 2],
    hi: [f64; 2],
    title: &str,
) -> std::io::Result<()> {
    let (plot, margin, bar) = (640usize, 40usize, 110usize);
    let aspect = (hi[1] - lo[1]) / (hi[0] - lo[0]);
    let ph = ((plot as f64) * aspect).round().clamp(120.0, 1200.0) as usize;
    let mut c = Canvas::new(plot + 2 * margin + bar, ph + 2 * margin);
    let vmax = value
        .iter()
        .zip(walls)
        .filter(|(_, w)| !**w)
        .map(|(v, _)| *v)
        .fold(0.0f64, f64::max)
        .max(1e-300);
    let r = (plot as f64 / (pos.len() as f64).sqrt() * 0.45).clamp(1.0, 6.0);
    let to_px = |p: &[f64; 2]| {
        (
            margin as f64 + (p[0] - lo[0]) / (hi[0] - lo[0]) * plot as f64,
            margin as f64 + (hi[1] - p[1]) / (hi[1] - lo[1]) * ph as f64,
        )
    };
    for ((p, v), w) in pos.iter().zip(value).zip(walls) {
        let (x, y) = to_px(p);
        let col = if *w { GREY } else { colormap(v / vmax) };
        c.disc(x, y, r, col);
    }
    // frame
    let (x0, y0) = (margin as f64, margin as f64);
    let (x1, y1) = ((margin + plot) as f64, (margin + ph) as f64);
    for (a, b, cc, d) in [
        (x0, y0, x1, y0),
        (x1, y0, x1, y1),
        (x1, y1, x0, y1),
        (x0, y1, x0, y0),
    ] {
        c.line(a, b, cc, d, BLACK);
    }
    // colour bar
    let bx = (2 * margin + plot) as i64;
    for k in 0..ph {
        let t = 1.0 - k as f64 / (ph - 1) as f64;
        c.rect(
            bx,
            (margin + k) as i64,
            bx + 20,
            (margin + k) as i64,
            colormap(t),
        );
    }
    for k in 0..=4 {
        let t = k as f64 / 4.0;
        let y = margin as f64 + (1.0 - t) * (ph - 1) as f64;
        c.line(bx as f64 + 20.0, y, bx as f64 + 25.0, y, BLACK);
        c.text(bx + 28, y as i64 - 5, 2, &label(t * vmax), BLACK);
    }
    c.text(bx, 10, 2, "|u|", BLACK);
    c.text(margin as i64, 10, 2, title, BLACK);
    c.save(path)
}

/// One plotted series: legend label, points (x, y) and colour.
pub type Series<'a> = (&'a str, &'a [(f64, f64)], [u8; 3]);

/// Line plot of several series (x, y) with axes and a legend; `log_y` plots log10 y.
pub fn lines(
    path: &Path,
    series: &[Series<'_>],
    x_label: &str,
    log_y: bool,
    title: &str,
) -> std::io::Result<()> {
    // The legend sits in its own column right of the plot area.
    let legend_w = 8 * series
        .iter()
        .map(|s| s.0.chars().count())
        .max()
        .unwrap_or(0)
        + 60;
    let (pw, h, m) = (760usize, 480usize, 70usize);
    let w = pw + legend_w;
    let mut c = Canvas::new(w, h);
    let tr = |y: f64| {
        if log_y {
            y.abs().max(1e-300).log10()
        } else {
            y
        }
    };
    let pts = || series.iter().flat_map(|s| s.1.iter());
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts() {
        if x.is_finite() && y.is_finite() {
            xmin = xmin.min(x);
            xmax = xmax.max(x);
            ymin = ymin.min(tr(y));
            ymax = ymax.max(tr(y));
        }
    }
    if xmin >= xmax {
        xmax = xmin + 1.0;
    }
    if ymin >= ymax {
        ymax = ymin + 1.0;
    }
    let pad = 0.05 * (ymax - ymin);
    let (ymin, ymax) = (ymin - pad, ymax + pad);
    let px = |x: f64| m as f64 + (x - xmin) / (xmax - xmin) * (pw - 2 * m) as f64;
    let py = |y: f64| (h - m) as f64 - (tr(y) - ymin) / (ymax - ymin) * (h - 2 * m) as f64;
    c.line(
        m as f64,
        (h - m) as f64,
        (pw - m) as f64,
        (h - m) as f64,
        BLACK,
    );
    c.line(m as f64, m as f64, m as f64, (h - m) as f64, BLACK);
    for k in 0..=4 {
        let t = k as f64 / 4.0;
        let (x, y) = (xmin + t * (xmax - xmin), ymin + t * (ymax - ymin));
        let (sx, sy) = (px(x), (h - m) as f64 - t * (h - 2 * m) as f64);
        c.line(sx, (h - m) as f64, sx, (h - m + 5) as f64, BLACK);
        c.text(sx as i64 - 12, (h - m + 10) as i64, 2, &label(x), BLACK);
        c.line((m - 5) as f64, sy, m as f64, sy, BLACK);
        let yl = if log_y {
            format!("{:.1e}", 10f64.powf(y))
        } else {
            label(y)
        };
        c.text(4, sy as i64 - 5, 2, &yl, BLACK);
    }
    c.text((pw / 2) as i64 - 30, (h - 25) as i64, 2, x_label, BLACK);
    c.text(m as i64, 20, 2, title, BLACK);
    for (k, (name, s, col)) in series.iter().enumerate() {
        for win in s.windows(2) {
            let (a, b) = (win[0], win[1]);
            if a.1.is_finite() && b.1.is_finite() {
                c.line(px(a.0), py(a.1), px(b.0), py(b.1), *col);
            }
        }
        for &(x, y) in s.iter() {
            if y.is_finite() {
                c.disc(px(x), py(y), 2.0, *col);
            }
        }
        let ly = (m + 10 + 16 * k) as i64;
        let lx = (pw - m + 20) as i64;
        c.rect(lx, ly, lx + 15, ly + 8, *col);
        c.text(lx + 20, ly, 2, name, BLACK);
    }
    c.save(path)
}
