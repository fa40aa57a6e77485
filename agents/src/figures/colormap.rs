//! The colour map of every heatmap.

/// Coefficients of a degree-6 polynomial per channel (lowest degree first), Matt Zucker's CC0
/// least-squares fit of matplotlib's viridis. A polynomial keeps the module free of a 256-row
/// table, and its error (at most about 3/255 per channel, largest at the two ends) is below what
/// the eye can tell apart on a screen.
const COEFFICIENTS: [[f64; 3]; 7] = [
    [
        0.277_727_327_223_417_7,
        0.005_407_344_544_966_578,
        0.334_099_805_335_306_1,
    ],
    [0.105_093_043_108_577_4, 1.404_613_529_898_575, 1.384_590_162_594_685],
    [
        -0.330_861_828_725_556_3,
        0.214_847_559_468_213,
        0.095_095_163_028_236_59,
    ],
    [-4.634_230_498_983_486, -5.799_100_973_351_585, -19.332_440_956_279_87],
    [6.228_269_936_347_081, 14.179_933_366_805_09, 56.690_552_600_681_05],
    [4.776_384_997_670_288, -13.745_145_377_746_01, -65.353_032_633_372_34],
    [-5.435_455_855_934_631, 4.645_852_612_178_535, 26.312_435_249_583_2],
];

/// Grey for cells without a value (NaN): viridis never comes close to a neutral grey, so a
/// missing cell cannot be mistaken for a low or a high one.
pub const NAN_COLOUR: [u8; 3] = [190, 190, 190];

/// Viridis at `t` in [0, 1] (0 dark purple, 1 yellow) as 8-bit RGB.
///
/// Viridis is perceptually uniform and stays readable in grey print and for the common colour
/// vision deficiencies, so equal steps in success rate or force look like equal steps.
/// `t` outside [0, 1] is clamped, and NaN gives [`NAN_COLOUR`], so callers can pass a
/// normalised value straight through.
pub fn viridis(t: f64) -> [u8; 3] {
    if t.is_nan() {
        return NAN_COLOUR;
    }
    let t = t.clamp(0.0, 1.0);
    let mut rgb = [0u8; 3];
    for (channel, out) in rgb.iter_mut().enumerate() {
        let value = COEFFICIENTS.iter().rev().fold(0.0, |acc, c| acc * t + c[channel]);
        // The cast cannot overflow: the value is clamped to [0, 255] first.
        *out = (value.clamp(0.0, 1.0) * 255.0).round() as u8;
    }
    rgb
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Entries 0, 128 and 255 of matplotlib's 256-entry viridis table, in [0, 1].
    const REFERENCE: [(f64, [f64; 3]); 3] = [
        (0.0, [0.267_004, 0.004_874, 0.329_415]),
        (128.0 / 255.0, [0.127_568, 0.566_949, 0.550_556]),
        (1.0, [0.993_248, 0.906_157, 0.143_936]),
    ];

    #[test]
    fn matches_reference_viridis_within_four_levels() {
        for (t, reference) in REFERENCE {
            let got = viridis(t);
            for c in 0..3 {
                let want = reference[c] * 255.0;
                assert!(
                    (f64::from(got[c]) - want).abs() <= 4.0,
                    "t = {t}, channel {c}: got {}, want {want:.1}",
                    got[c]
                );
            }
        }
    }

    #[test]
    fn lightness_increases_monotonically() {
        // Perceptual uniformity implies at least a monotone luma; a wrong coefficient breaks it.
        let luma = |rgb: [u8; 3]| 0.2126 * f64::from(rgb[0]) + 0.7152 * f64::from(rgb[1]) + 0.0722 * f64::from(rgb[2]);
        let mut previous = luma(viridis(0.0));
        for i in 1..=100 {
            let current = luma(viridis(f64::from(i) / 100.0));
            assert!(current > previous - 0.5, "luma drops at t = {}", i as f64 / 100.0);
            previous = current;
        }
        assert!(luma(viridis(1.0)) - luma(viridis(0.0)) > 150.0);
    }

    #[test]
    fn clamps_and_flags_missing() {
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), NAN_COLOUR);
    }
}
