//! Frequency spectrum of the DTE over the recorded cycles (docs/MODEL.md,
//! "Analyses of a sweep"): the amplitude of each Fourier component of
//! q − mean(q), at frequencies in units of the mesh frequency. With M recorded
//! cycles of N steps the resolution is f_m / M, and the frequencies k/M
//! (k = 0 … orders·M) are the bins of one FFT of the series (no windowing: a
//! periodic response puts its lines on bins).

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
