//! Frequency spectrum of the DTE over the recorded cycles (docs/MODEL.md,
//! "Analyses of a sweep"): the amplitude of each Fourier component of
//! q − mean(q), at frequencies in units of the mesh frequency. With M recorded
//! cycles of N steps the resolution is f_m / M, and the frequencies k/M
//! (k = 0 … orders·M) are the bins of one FFT of the series. A sweep's record
//! and the figures take it through a Hann window ([`hann_amplitude_spectrum`]);
//! a `simulate` summary keeps it unwindowed ([`amplitude_spectrum`]: a
//! periodic response puts its lines on bins either way).

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// The one-sided amplitude spectrum of `samples` (N per mesh cycle, whole
/// cycles): (f / f_m, amplitude in the samples' unit) for f/f_m up to `orders`.
/// One FFT of the whole series (rustfft, any length), so its bins are exactly
/// the k/M of a direct DFT.
pub fn amplitude_spectrum(samples: &[f64], steps_per_cycle: u32, orders: f64) -> Vec<(f64, f64)> {
    let n = samples.len();
    if n == 0 {
        return Vec::new();
    }
    let cycles = n as f64 / steps_per_cycle as f64;
    let mean = samples.iter().sum::<f64>() / n as f64;
    let bins = ((orders * cycles).floor() as usize).min(n / 2);
    let mut buffer: Vec<Complex<f64>> = samples
        .iter()
        .map(|&q| Complex::new(q - mean, 0.0))
        .collect();
    // One planner per thread: it caches the plan of each length, and a
    // sweep's members share one length.
    thread_local! {
        static PLANNER: std::cell::RefCell<FftPlanner<f64>> = std::cell::RefCell::new(FftPlanner::new());
    }
    let fft = PLANNER.with(|planner| planner.borrow_mut().plan_fft_forward(n));
    fft.process(&mut buffer);
    buffer[..=bins]
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let scale = if k == 0 { 1.0 } else { 2.0 };
            (k as f64 / cycles, scale * c.norm() / n as f64)
        })
        .collect()
}

/// The `count` strongest lines, strongest first (local maxima above zero order).
pub fn strongest_lines(spectrum: &[(f64, f64)], count: usize) -> Vec<(f64, f64)> {
    let mut peaks: Vec<(f64, f64)> = spectrum
        .windows(3)
        .filter(|w| w[1].1 >= w[0].1 && w[1].1 >= w[2].1 && w[1].0 > 0.0)
        .map(|w| w[1])
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(count);
    peaks
}

/// As [`amplitude_spectrum`], with the series multiplied by a Hann window
/// first (w = sin²(πn/N)) and the amplitudes divided by its mean (½), so a
/// line on a bin keeps its amplitude: leakage from a line off the bins
/// (a quasi-periodic or chaotic response) falls as 1/k³ instead of 1/k,
/// for a main lobe of ±1 bin (an equivalent noise bandwidth of 1.5 bins).
/// What the figures draw and a sweep's record keeps (`/sweep/spectrum`);
/// a `simulate` summary keeps the unwindowed spectrum.
pub fn hann_amplitude_spectrum(
    samples: &[f64],
    steps_per_cycle: u32,
    orders: f64,
) -> Vec<(f64, f64)> {
    let n = samples.len();
    if n == 0 {
        return Vec::new();
    }
    let mean = samples.iter().sum::<f64>() / n as f64;
    let windowed: Vec<f64> = samples
        .iter()
        .enumerate()
        .map(|(i, &q)| {
            let w = (std::f64::consts::PI * i as f64 / n as f64).sin().powi(2);
            2.0 * w * (q - mean)
        })
        .collect();
    amplitude_spectrum(&windowed, steps_per_cycle, orders)
}

/// The window a spectrum was taken through, as a sweep file records it
/// (`/sweep/spectrum`'s `window`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Window {
    /// None: files written before the record's spectrum was windowed.
    #[default]
    None,
    /// [`hann_amplitude_spectrum`].
    Hann,
}

impl Window {
    /// The record's word: "hann", or "" for none (what older files hold).
    pub fn name(self) -> &'static str {
        match self {
            Window::None => "",
            Window::Hann => "hann",
        }
    }

    /// The window a record's word names; None for a word this build does
    /// not know.
    pub fn from_name(name: &str) -> Option<Window> {
        match name {
            "" => Some(Window::None),
            "hann" => Some(Window::Hann),
            _ => None,
        }
    }

    /// How a caption says it: "Hann window" or "no window".
    pub fn describe(self) -> &'static str {
        match self {
            Window::None => "no window",
            Window::Hann => "Hann window",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line on a bin keeps its amplitude under the window; one between
    /// bins leaks far less a few bins away than without it.
    #[test]
    fn the_hann_window_keeps_a_lines_amplitude_and_cuts_its_leakage() {
        let steps = 16u32;
        let cycles = 64usize;
        let on_bin: Vec<f64> = (0..steps as usize * cycles)
            .map(|i| 3.0 * (std::f64::consts::TAU * i as f64 / steps as f64).cos())
            .collect();
        let windowed = hann_amplitude_spectrum(&on_bin, steps, 2.0);
        let line = windowed[cycles];
        assert!(
            (line.0 - 1.0).abs() < 1e-12 && (line.1 - 3.0).abs() < 1e-9,
            "{line:?}"
        );
        // 1.5 cycles of the series between bins (f = 0.5234 fₘ).
        let off: Vec<f64> = (0..steps as usize * cycles)
            .map(|i| (std::f64::consts::TAU * 0.5234 * i as f64 / steps as f64).cos())
            .collect();
        let plain = amplitude_spectrum(&off, steps, 2.0);
        let hann = hann_amplitude_spectrum(&off, steps, 2.0);
        let far = (0.5234 * cycles as f64).round() as usize + 8;
        assert!(
            hann[far].1 < 0.05 * plain[far].1,
            "{} vs {}",
            hann[far].1,
            plain[far].1
        );
    }

    /// A pure tone halfway between two bins (the worst case): the Hann
    /// spectrum's largest bin recovers its amplitude within the window's
    /// scalloping loss, 1 − sinc(½)/(1 − ½²) = 15.1 % (1.42 dB; the
    /// unwindowed FFT's is 1 − sinc(½) = 36.3 %, 3.92 dB), at a nearest bin,
    /// and twenty bins away it leaks less than 1 % of what the unwindowed
    /// FFT leaks there (1/(δ² − 1) = 0.24 % at δ = 20.5 bins).
    #[test]
    fn a_tone_between_bins_is_recovered_within_the_scalloping_loss() {
        let (steps, cycles) = (16u32, 300usize);
        // 2.3 + ½ bin: f = (2.3 · 300 + 0.5) / 300 fₘ, amplitude 1.7.
        let bin = 690.5;
        let f = bin / cycles as f64;
        let tone: Vec<f64> = (0..steps as usize * cycles)
            .map(|i| 1.7 * (std::f64::consts::TAU * f * i as f64 / steps as f64 + 0.3).sin())
            .collect();
        let hann = hann_amplitude_spectrum(&tone, steps, 4.0);
        let plain = amplitude_spectrum(&tone, steps, 4.0);
        let peak = |s: &[(f64, f64)]| strongest_lines(s, 1)[0];
        let (at, amplitude) = peak(&hann);
        assert!((at * cycles as f64 - bin).abs() <= 0.5 + 1e-9, "{at}");
        let hann_loss = 1.0 - amplitude / 1.7;
        assert!((0.0..=0.152).contains(&hann_loss), "Hann loss {hann_loss}");
        let plain_loss = 1.0 - peak(&plain).1 / 1.7;
        assert!(plain_loss > 0.35, "unwindowed loss {plain_loss}");
        let far = (bin + 20.5) as usize;
        assert!(
            hann[far].1 < 0.01 * plain[far].1,
            "{} vs {}",
            hann[far].1,
            plain[far].1
        );
    }
}
