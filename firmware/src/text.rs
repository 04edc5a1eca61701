//! A fixed-size text line built without `core::fmt` (whose machinery carries panic paths and
//! several KiB of flash): strings, integers and fixed-point decimals only. Text beyond the
//! capacity is cut, never a panic.

/// A line of at most `N` bytes.
#[derive(Debug, Clone)]
pub struct Line<const N: usize> {
    buf: [u8; N],
    len: usize,
}

impl<const N: usize> Default for Line<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Line<N> {
    /// An empty line.
    pub const fn new() -> Self {
        Self {
            buf: [0; N],
            len: 0,
        }
    }

    /// The bytes written so far.
    pub fn as_bytes(&self) -> &[u8] {
        self.buf.get(..self.len).unwrap_or_default()
    }

    /// The text written so far (always UTF-8: only `str` prefixes cut at char boundaries and
    /// ASCII digits are ever written).
    pub fn as_str(&self) -> &str {
        core::str::from_utf8(self.as_bytes()).unwrap_or_default()
    }

    fn byte(&mut self, b: u8) -> &mut Self {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
        self
    }

    /// Appends a string (cut at the last character that fits).
    pub fn str(&mut self, s: &str) -> &mut Self {
        for c in s.chars() {
            let mut tmp = [0u8; 4];
            let enc = c.encode_utf8(&mut tmp).as_bytes();
            if self.len + enc.len() > N {
                break;
            }
            for &b in enc {
                self.byte(b);
            }
        }
        self
    }

    /// Appends an unsigned integer in decimal.
    pub fn u64(&mut self, mut v: u64) -> &mut Self {
        let mut digits = [0u8; 20];
        let mut n = 0;
        loop {
            if let Some(d) = digits.get_mut(n) {
                *d = b'0' + (v % 10) as u8;
            }
            n += 1;
            v /= 10;
            if v == 0 || n >= digits.len() {
                break;
            }
        }
        for i in (0..n).rev() {
            if let Some(&d) = digits.get(i) {
                self.byte(d);
            }
        }
        self
    }

    /// Appends `v` with `decimals` digits after the point (rounded; at most 6), or `nan` / `inf`.
    pub fn f32(&mut self, v: f32, decimals: u32) -> &mut Self {
        if v.is_nan() {
            return self.str("nan");
        }
        if v.is_infinite() {
            return self.str(if v > 0.0 { "inf" } else { "-inf" });
        }
        let decimals = decimals.min(6);
        let scale = 10u64.pow(decimals); // 1 ..= 10^6, never zero
        let scaled = libm_round(f64::from(v).abs() * scale as f64);
        // Values beyond u64 are far outside anything a vehicle reports; saturate.
        let scaled = if scaled >= 1.8e19 {
            u64::MAX
        } else {
            scaled as u64
        };
        if v < 0.0 && scaled != 0 {
            self.byte(b'-');
        }
        // `checked_*` instead of `/` and `%`: the divisor is never zero, and this way no
        // division-by-zero panic path is compiled in.
        self.u64(scaled.checked_div(scale).unwrap_or(0));
        if decimals > 0 {
            self.byte(b'.');
            let frac = scaled.checked_rem(scale).unwrap_or(0);
            let mut div = scale / 10;
            while let Some(d) = frac.checked_div(div) {
                self.byte(b'0' + (d % 10) as u8);
                div /= 10;
            }
        }
        self
    }
}

/// Round half away from zero for non-negative values (no `std`, no libm dependency needed).
fn libm_round(x: f64) -> f64 {
    let t = x as u64 as f64; // truncation; saturates for huge x
    if x - t >= 0.5 { t + 1.0 } else { t }
}
