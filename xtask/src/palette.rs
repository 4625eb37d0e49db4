//! The series colours shared by the xtask figures (a qualitative palette, cycled).

use plotters::style::RGBColor;

const SERIES: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// Colour of series `i` (cycles after six).
pub fn palette(i: usize) -> RGBColor {
    SERIES[i % SERIES.len()]
}
