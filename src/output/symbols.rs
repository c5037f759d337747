//! The symbols and units of every figure's axes, in one place: the
//! figures' own descriptions as constants, and [`typeset`], which every axis
//! and colour-bar description passes through when it is drawn
//! (src/output/figure.rs, heat.rs), so the labels the records and the
//! terminal keep in ASCII (`x1'`, `A_e`, `b0`, `Fp / Fs`, from
//! `crate::sweep::keys`, `maps`, `starts`) are drawn typeset (x₁′, Aₑ, b₀,
//! Fₚ / Fₛ).
//!
//! One unit per quantity across figures: DTE q in µm, its rate q̇ = dq/dt in
//! m/s, speed n in rpm, pressure angles in °, frequency in mesh orders f/fₘ
//! (in Hz, f, only where the Campbell diagram draws natural frequencies),
//! spectra in dB re 1 µm, shares in % of the recorded steps, the LLE per mesh
//! period. (Start offsets keep the config's units: a rate r′ = dr/dτ in µm per
//! mesh period, the derivative in τ = t/T marked with a prime, not the dot of
//! d/dt.)
//!
//! q̇ is q followed by U+0307 (combining dot above): the embedded DejaVu Sans
//! has the mark and a `mark` GPOS feature, and usvg (rustybuzz) places it
//! over the q in the SVG-derived PNGs and PDFs; plotters' own bitmap
//! backend (a build without the `pdf` feature) draws the zero-width mark
//! without shaping, just right of the q's centre.

/// The swept or drawn speed of gear 1, rpm: the label a speed axis carries
/// for its 1000-rpm majors (src/output/ticks.rs keys on "(rpm)"), and what
/// [`typeset`] makes of the sweep key's "gear 1 speed (rpm)".
pub const SPEED_LABEL: &str = "gear 1 speed n (rpm)";
/// A frequency in Hz (the Campbell diagram's natural and excitation
/// frequencies); spectra use mesh orders, [`ORDER_LABEL`].
pub const FREQUENCY_LABEL: &str = "frequency f (Hz)";
/// DTE, µm.
pub const Q_LABEL: &str = "DTE q (µm)";
/// DTE at the Poincaré section, µm (bifurcation diagrams).
pub const SECTION_Q_LABEL: &str = "DTE q at the Poincaré section (µm)";
/// DTE rate, m/s.
pub const RATE_LABEL: &str = "DTE rate q\u{307} (m/s)";
/// Time in mesh periods.
pub const TAU_LABEL: &str = "τ = t / T (mesh periods since recording start)";
/// The dynamic pressure angle, °.
pub const ALPHA_LABEL: &str = "dynamic pressure angle α (°)";
/// Frequency in mesh orders.
pub const ORDER_LABEL: &str = "frequency f / fₘ (mesh orders)";
/// A DTE spectrum's amplitude, dB re 1 µm.
pub const DB_LABEL: &str = "amplitude of q (dB re 1 µm)";
/// The largest Lyapunov exponent, per mesh period (the unit it is classed in).
pub const LLE_LABEL: &str = "LLE λ (per mesh period)";
/// The load dynamic magnification factor (Eq. 30).
pub const LDMF_LABEL: &str = "LDMF = max Fₚ / Fₛ";
/// Meshing-state shares, % of the recorded steps (short: each panel of the
/// stack draws it, and the title says what a share counts).
pub const SHARE_LABEL: &str = "share (%)";
/// The back-contact share on its log panel, %.
pub const BACK_SHARE_LABEL: &str = "back (%)";
/// The back-contact share map, %.
pub const BACK_SHARE_MAP_LABEL: &str = "back-contact share (% of recorded steps)";

/// Whole descriptions drawn with their symbol added.
const PHRASES: &[(&str, &str)] = &[
    ("gear 1 speed (rpm)", SPEED_LABEL),
    (
        "nominal pressure angle (°)",
        "nominal pressure angle α₀ (°)",
    ),
];

/// Symbols written in ASCII and how they are drawn.
const SYMBOLS: &[(&str, &str)] = &[("dq/dt", "q\u{307}"), ("A_e", "Aₑ"), ("Fp / Fs", "Fₚ / Fₛ")];

/// `label` as a figure draws it: a symbol of one letter and a digit (x1,
/// y2, b0; a word of its own) with the digit subscripted, a prime after a
/// symbol of one letter (and its digit) as ′ (a Δ before it kept), and the ASCII forms of
/// [`SYMBOLS`] and the whole descriptions of [`PHRASES`] typeset. A label
/// already typeset comes back unchanged.
pub fn typeset(label: &str) -> String {
    if let Some(&(_, drawn)) = PHRASES.iter().find(|(plain, _)| *plain == label) {
        return drawn.to_string();
    }
    let mut text = label.to_string();
    for (plain, drawn) in SYMBOLS {
        text = text.replace(plain, drawn);
    }
    let mut out = String::with_capacity(text.len() + 8);
    let mut rest = text.as_str();
    while let Some(c) = rest.chars().next() {
        let word_len = rest
            .char_indices()
            .find(|&(_, c)| !c.is_alphanumeric())
            .map_or(rest.len(), |(i, _)| i);
        if word_len == 0 {
            out.push(c);
            rest = &rest[c.len_utf8()..];
            continue;
        }
        let mut word = &rest[..word_len];
        rest = &rest[word_len..];
        // An increment's Δ before a symbol (Δx1′) is not part of it.
        if let Some(symbol) = word.strip_prefix('Δ') {
            out.push('Δ');
            word = symbol;
        }
        let mut letters = word.chars();
        let symbol = match (letters.next(), letters.next(), letters.next()) {
            (Some(l), None, None) if l.is_ascii_alphabetic() => Some(l.to_string()),
            (Some(l), Some(d), None) if l.is_ascii_alphabetic() && d.is_ascii_digit() => {
                Some(format!("{l}{}", subscript(d)))
            }
            _ => None,
        };
        match symbol {
            Some(symbol) => {
                out.push_str(&symbol);
                if let Some(after) = rest.strip_prefix('\'') {
                    out.push('′');
                    rest = after;
                }
            }
            None => out.push_str(word),
        }
    }
    out
}

fn subscript(digit: char) -> char {
    char::from_u32(0x2080 + digit.to_digit(10).unwrap_or(0)).unwrap_or(digit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_symbols_are_typeset_and_typeset_labels_kept() {
        let cases = [
            (
                "start offset of x1' (µm per mesh period)",
                "start offset of x₁′ (µm per mesh period)",
            ),
            ("start offset of y2 (µm)", "start offset of y₂ (µm)"),
            (
                "initial Δx2′ (µm per mesh period)",
                "initial Δx₂′ (µm per mesh period)",
            ),
            ("half backlash b0 (µm)", "half backlash b₀ (µm)"),
            ("STE amplitude A_e (µm)", "STE amplitude Aₑ (µm)"),
            ("LDMF = max Fp / Fs", "LDMF = max Fₚ / Fₛ"),
            ("dq/dt (m/s)", "q\u{307} (m/s)"),
            ("gear 1 speed (rpm)", "gear 1 speed n (rpm)"),
            (
                "common mode max |x1 + x2|, |y1 + y2| (µm)",
                "common mode max |x₁ + x₂|, |y₁ + y₂| (µm)",
            ),
            // Not symbols: a word with a digit, a number, "gear 1".
            ("teeth of gear 1", "teeth of gear 1"),
            ("Eq. 7 frame", "Eq. 7 frame"),
            ("roughness Ra of gear 2 (µm)", "roughness Ra of gear 2 (µm)"),
            ("Young's modulus (GPa)", "Young's modulus (GPa)"),
        ];
        for (plain, drawn) in cases {
            assert_eq!(typeset(plain), drawn, "{plain}");
            assert_eq!(typeset(drawn), drawn, "{drawn} again");
        }
    }
}
