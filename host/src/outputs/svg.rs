//! A small SVG line-plot writer: axes with ticks and units, several series, a legend.

use std::fmt::Write;

/// One line of a plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text; an empty label gives the line no legend entry (a second line of a kind
    /// already named).
    pub label: String,
    /// CSS colour.
    pub color: &'static str,
    /// Dashed line.
    pub dashed: bool,
    /// Points `(x, y)` in plot units.
    pub points: Vec<(f64, f64)>,
}

/// A line plot.
#[derive(Debug, Clone, Default)]
pub struct Plot {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub xlabel: String,
    /// y-axis label with unit.
    pub ylabel: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Logarithmic axes.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
}

fn nice_step(range: f64, target: usize) -> f64 {
    let raw = range / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let n = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    n * mag
}

fn fmt_tick(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.1e}");
    }
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    format!("{v:.decimals$}")
}

/// `s` as XML text or attribute content: `& < > " '` escaped, control characters that XML 1.0
/// cannot represent (all below U+0020 but tab, newline and carriage return) replaced by U+FFFD.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\t' | '\n' | '\r' => o.push(c),
            c if (c as u32) < 0x20 || c == '\u{fffe}' || c == '\u{ffff}' => o.push('\u{fffd}'),
            c => o.push(c),
        }
    }
    o
}

impl Plot {
    /// Renders the plot as an SVG document (800 x 500 px).
    pub fn to_svg(&self) -> String {
        let (w, h) = (800.0, 500.0);
        let (ml, mr, mt, mb) = (90.0, 30.0, 50.0, 70.0);
        let tx = |v: f64| if self.log_x { v.max(1e-300).log10() } else { v };
        let ty = |v: f64| if self.log_y { v.max(1e-300).log10() } else { v };
        let pts = || {
            self.series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|p| p.0.is_finite() && p.1.is_finite())
        };
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in pts() {
            x0 = x0.min(tx(x));
            x1 = x1.max(tx(x));
            y0 = y0.min(ty(y));
            y1 = y1.max(ty(y));
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if x1 - x0 <= 0.0 {
            x1 = x0 + 1.0;
        }
        // A constant curve, or one that varies at round-off only (a velocity of 0.5 +- 1e-16),
        // is drawn on a unit range: a range below the resolution of the values would make
        // ticks that the step cannot count (`k + 1 == k`).
        if y1 - y0 <= 1e-12 * y0.abs().max(y1.abs()) {
            y0 -= 0.5;
            y1 += 0.5;
        }
        let pad = 0.05 * (y1 - y0);
        y0 -= pad;
        y1 += pad;
        let px = |x: f64| ml + (tx(x) - x0) / (x1 - x0) * (w - ml - mr);
        let py = |y: f64| h - mb - (ty(y) - y0) / (y1 - y0) * (h - mt - mb);
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="13">"#
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="28" text-anchor="middle" font-size="16">{}</text>"#,
            w / 2.0,
            esc(&self.title)
        );
        // Grid and ticks.
        let axis = |lo: f64, hi: f64, log: bool| -> Vec<(f64, String)> {
            if log {
                let mut v = Vec::new();
                let mut e = lo.floor();
                while e <= hi.ceil() {
                    if e >= lo - 1e-9 && e <= hi + 1e-9 {
                        v.push((10f64.powf(e), format!("1e{}", e as i64)));
                    }
                    e += 1.0;
                }
                v
            } else {
                let st = nice_step(hi - lo, 8);
                let mut v = Vec::new();
                let mut k = (lo / st).ceil();
                // At most a few dozen ticks, whatever the range (a step too small for `k` to
                // count would loop forever).
                while k * st <= hi + 1e-9 * st && v.len() < 64 {
                    // Integer multiples of the step, so zero is exactly zero.
                    let t = k * st;
                    v.push((t, fmt_tick(t, st)));
                    k += 1.0;
                }
                v
            }
        };
        for (v, label) in axis(x0, x1, self.log_x) {
            let x = px(v);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#ddd"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
                mt,
                h - mb,
                h - mb + 18.0,
                esc(&label)
            );
        }
        for (v, label) in axis(y0, y1, self.log_y) {
            let y = py(v);
            let _ = writeln!(
                s,
                r##"<line x1="{ml}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
                w - mr,
                ml - 6.0,
                y + 4.0,
                esc(&label)
            );
        }
        let _ = writeln!(
            s,
            r#"<rect x="{ml}" y="{mt}" width="{:.1}" height="{:.1}" fill="none" stroke="black"/>"#,
            w - ml - mr,
            h - mt - mb
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            ml + (w - ml - mr) / 2.0,
            h - 20.0,
            esc(&self.xlabel)
        );
        let _ = writeln!(
            s,
            r#"<text x="20" y="{:.1}" text-anchor="middle" transform="rotate(-90 20 {:.1})">{}</text>"#,
            mt + (h - mt - mb) / 2.0,
            mt + (h - mt - mb) / 2.0,
            esc(&self.ylabel)
        );
        let named = self.series.iter().filter(|se| !se.label.is_empty()).count();
        if named > 0 {
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="224" height="{:.1}" fill="white" fill-opacity="0.85" stroke="#999"/>"##,
                w - mr - 236.0,
                mt + 4.0,
                18.0 * named as f64 + 6.0
            );
        }
        let mut k = 0;
        for se in &self.series {
            let mut d = String::new();
            for &(x, y) in se.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
                let _ = write!(d, "{:.2},{:.2} ", px(x), py(y));
            }
            let dash = if se.dashed { r#" stroke-dasharray="6 4""# } else { "" };
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.6"{dash}/>"#,
                d.trim_end(),
                se.color
            );
            if se.label.is_empty() {
                continue;
            }
            let ly = mt + 16.0 + 18.0 * k as f64;
            k += 1;
            let lx = w - mr - 230.0;
            let _ = writeln!(
                s,
                r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{}" stroke-width="2"{dash}/><text x="{}" y="{}">{}</text>"#,
                lx + 24.0,
                se.color,
                lx + 30.0,
                ly + 4.0,
                esc(&se.label)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}
