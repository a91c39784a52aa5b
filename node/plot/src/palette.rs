//! Colours a reader can tell apart: a qualitative palette for unrelated series (Tableau 10,
//! the default of matplotlib) and a sequential one for series ordered by a parameter (root
//! loci over a sweep: viridis, perceptually uniform, readable in grey), cut before its pale
//! yellow end, which vanishes on white.

use plotters::style::RGBColor;

/// Tableau 10 (matplotlib's `tab10`).
const QUALITATIVE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Viridis at 0, 0.25, 0.5, 0.75 and 0.9 (matplotlib's table).
const SEQUENTIAL: [(u8, u8, u8); 5] = [(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (189, 223, 38)];

/// The `i`-th colour of the qualitative palette (it repeats after 10).
pub fn qualitative(i: usize) -> RGBColor {
    QUALITATIVE[i % QUALITATIVE.len()]
}

/// Series `i` of `n` ordered ones: viridis from dark purple (first) to green-yellow (last).
pub fn sequential(i: usize, n: usize) -> RGBColor {
    let t = if n > 1 { i as f64 / (n - 1) as f64 } else { 0.0 };
    let x = t.clamp(0.0, 1.0) * (SEQUENTIAL.len() - 1) as f64;
    let k = (x.floor() as usize).min(SEQUENTIAL.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (SEQUENTIAL[k], SEQUENTIAL[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_repeats() {
        assert_eq!(sequential(0, 5), RGBColor(68, 1, 84));
        assert_eq!(sequential(4, 5), RGBColor(189, 223, 38));
        assert_eq!(qualitative(10), qualitative(0));
        assert_ne!(qualitative(0), qualitative(1));
    }
}
