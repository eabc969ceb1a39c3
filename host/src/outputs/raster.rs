//! Raster images for the SVG maps of large lattices: a minimal PNG encoder (8-bit RGBA, one
//! zlib-compressed IDAT chunk, filter 0) and base64, so a map embeds one `<image>` instead of
//! one SVG element per particle.

use flate2::{write::ZlibEncoder, Compression, Crc};
use std::io::Write;

/// An RGBA image, row-major from the top row, transparent where nothing was drawn.
pub struct Canvas {
    /// Width [px].
    pub w: usize,
    /// Height [px].
    pub h: usize,
    px: Vec<[u8; 4]>,
}

impl Canvas {
    /// A transparent `w x h` canvas.
    pub fn new(w: usize, h: usize) -> Canvas {
        Canvas { w, h, px: vec![[0; 4]; w * h] }
    }

    /// Sets pixel `(x, y)` (x to the right, y down) to an opaque colour; outside: nothing.
    pub fn set(&mut self, x: i64, y: i64, rgb: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = [rgb[0], rgb[1], rgb[2], 255];
        }
    }

    /// A filled disc of radius `r` px centred at `(x, y)` (at least the pixel holding the centre).
    pub fn disc(&mut self, x: f64, y: f64, r: f64, rgb: [u8; 3]) {
        let (cx, cy) = (x.floor() as i64, y.floor() as i64);
        self.set(cx, cy, rgb);
        let k = r.ceil() as i64;
        for dy in -k..=k {
            for dx in -k..=k {
                let (px, py) = ((cx + dx) as f64 + 0.5, (cy + dy) as f64 + 0.5);
                if (px - x).powi(2) + (py - y).powi(2) <= r * r {
                    self.set(cx + dx, cy + dy, rgb);
                }
            }
        }
    }

    /// The PNG file.
    pub fn png(&self) -> Vec<u8> {
        let mut raw = Vec::with_capacity((4 * self.w + 1) * self.h);
        for row in self.px.chunks(self.w.max(1)) {
            raw.push(0);
            for p in row {
                raw.extend_from_slice(p);
            }
        }
        let mut z = ZlibEncoder::new(Vec::new(), Compression::default());
        let _ = z.write_all(&raw);
        let idat = z.finish().unwrap_or_default();
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(&(self.w as u32).to_be_bytes());
        ihdr.extend_from_slice(&(self.h as u32).to_be_bytes());
        ihdr.extend_from_slice(&[8, 6, 0, 0, 0]); // 8 bits, RGBA, deflate, filter 0, no interlace
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        for (ty, data) in [(b"IHDR", &ihdr[..]), (b"IDAT", &idat[..]), (b"IEND", &[][..])] {
            out.extend_from_slice(&(data.len() as u32).to_be_bytes());
            let mut crc = Crc::new();
            crc.update(ty);
            crc.update(data);
            out.extend_from_slice(ty);
            out.extend_from_slice(data);
            out.extend_from_slice(&crc.sum().to_be_bytes());
        }
        out
    }

    /// An SVG `<image>` element showing the canvas at `(x, y)` with size `w x h` (SVG units),
    /// pixels kept sharp.
    pub fn svg_image(&self, x: f64, y: f64, w: f64, h: f64) -> String {
        format!(
            r#"<image x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}" preserveAspectRatio="none" style="image-rendering:pixelated" href="data:image/png;base64,{}"/>"#,
            base64(&self.png())
        )
    }
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(b.len().div_ceil(3) * 4);
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 4648 section 10 test vectors.
    #[test]
    fn base64_vectors() {
        for (i, o) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("fooba", "Zm9vYmE="), ("foobar", "Zm9vYmFy")] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }

    /// The PNG's chunk CRCs: IEND's is the fixed value of the PNG specification (0xAE426082).
    #[test]
    fn png_iend_crc() {
        let p = Canvas::new(2, 1).png();
        assert_eq!(&p[p.len() - 4..], &[0xae, 0x42, 0x60, 0x82]);
        assert_eq!(&p[..8], b"\x89PNG\r\n\x1a\n");
    }
}
