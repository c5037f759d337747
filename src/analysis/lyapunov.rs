//! Largest Lyapunov exponent by two nearby trajectories (Benettin et al. 1980):
//! a shadow trajectory starts d0 away from the reference, and once per mesh
//! period their separation d in a scaled state is measured, ln(d/d0)
//! accumulated and the shadow pulled back to distance d0 along the same
//! direction. Jacobians are never formed: the backlash and clearance make the
//! vector field non-smooth, so a Jacobian is wrong at every contact switch
//! (docs/MODEL.md, "Largest Lyapunov exponent"). The shadow starts `align_cycles`
//! before the recording, so that the separation has turned into the most
//! expanding direction before it is averaged.
//!
//! Scaled state: displacements in µm, rates in µm per mesh period divided by
//! 2π (so a motion at the mesh frequency weighs its amplitude in both). The
//! free rigid-body rotation m, m' (which does not feed back into the forces and
//! has a zero exponent) is left out and copied from the reference.
//!
//! Its error: the recorded cycles are cut into `analysis.lyapunov_blocks`
//! blocks of equal length (the cycles left over count in the estimate but in
//! no block), and the standard error of the estimate is the spread of the
//! block means over √blocks (Flyvbjerg & Petersen 1989). Block means of
//! a few tens of cycles are nearly uncorrelated where a per-cycle spread is
//! not: ln(d/d0) of one cycle correlates with the next. The blocks' mean and
//! spread are accumulated by Welford's update, stable in the kernel's f32.
//!
//! Both backends run this: the CPU through [`crate::integrate::run`] with a
//! [`Shadow`], the GPU kernel through its mirror `renormalise` in
//! shaders/sweep.wgsl.

use crate::integrate::{bounded, member_start, run, Start};
use crate::model::params::ShadowDirection;
use crate::model::{Config, Params, Real, State};

/// Indices of the free rotation, left out of the separation.
const FREE: [usize; 2] = [5, 11];

/// The estimate and how it was made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lyapunov {
    /// Per mesh period (ln of the growth per cycle).
    pub per_cycle: f64,
    /// Per second: per_cycle / T.
    pub per_second: f64,
    /// Mesh cycles averaged over.
    pub cycles: u64,
    /// Standard error of `per_cycle` from the spread of the block means
    /// (NaN with fewer than two blocks).
    pub error_per_cycle: f64,
    /// The same per second.
    pub error_per_second: f64,
    /// Blocks the error was estimated from.
    pub blocks: u64,
}

impl Lyapunov {
    /// From a shadow's sums; None without an averaged cycle or for a
    /// non-finite sum. T = `period_s`.
    pub fn from_sums(sums: &LyapunovSums, period_s: f64) -> Option<Lyapunov> {
        let cycles = sums.cycles;
        (cycles > 0 && sums.log_sum.is_finite()).then(|| {
            let per_cycle = sums.log_sum / cycles as f64;
            let blocks = sums.blocks.count(cycles);
            let error_per_cycle = sums.blocks.standard_error(blocks);
            Lyapunov {
                per_cycle,
                per_second: per_cycle / period_s,
                cycles,
                error_per_cycle,
                error_per_second: error_per_cycle / period_s,
                blocks,
            }
        })
    }
}

/// What a shadow accumulates, on either backend: Σ ln(d/d0) over the
/// averaged renormalisations and the spread of its block means.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LyapunovSums {
    pub log_sum: f64,
    /// Averaged renormalisations.
    pub cycles: u64,
    pub blocks: BlockSpread,
}

/// Welford's running mean and sum of squared deviations of the block means
/// of ln(d/d0), blocks of `block_cycles` averaged cycles. Mirror: the block
/// update in `renormalise` of shaders/sweep.wgsl.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockSpread {
    pub block_cycles: u64,
    /// Σ ln(d/d0) of the block in progress.
    pub block_sum: f64,
    pub mean: f64,
    pub m2: f64,
}

impl BlockSpread {
    /// Blocks of `recorded / blocks` cycles (at least 1).
    pub fn new(recorded_cycles: u64, blocks: u32) -> BlockSpread {
        BlockSpread {
            block_cycles: (recorded_cycles / blocks.max(1) as u64).max(1),
            block_sum: 0.0,
            mean: 0.0,
            m2: 0.0,
        }
    }

    /// Adds the `averaged`-th averaged value (counted from 1), closing a block
    /// after every `block_cycles` of them.
    pub fn add(&mut self, value: f64, averaged: u64) {
        self.block_sum += value;
        if averaged.is_multiple_of(self.block_cycles) {
            let k = (averaged / self.block_cycles) as f64;
            let x = self.block_sum / self.block_cycles as f64;
            let delta = x - self.mean;
            self.mean += delta / k;
            self.m2 += delta * (x - self.mean);
            self.block_sum = 0.0;
        }
    }

    /// Whole blocks among `averaged` values.
    pub fn count(&self, averaged: u64) -> u64 {
        averaged / self.block_cycles
    }

    /// The standard error of the mean from `blocks` block means:
    /// sqrt(m2 / (blocks − 1) / blocks); NaN below two blocks.
    pub fn standard_error(&self, blocks: u64) -> f64 {
        match blocks {
            0 | 1 => f64::NAN,
            b => (self.m2.max(0.0) / (b - 1) as f64 / b as f64).sqrt(),
        }
    }
}

/// How the shadow runs: from `config.analysis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowPlan {
    /// d0 in the scaled state, µm.
    pub separation_um: f64,
    /// Cycles before the recording in which the shadow runs without averaging.
    pub align_cycles: u32,
    /// Blocks of the recorded cycles for the error estimate.
    pub blocks: u32,
    /// The direction the shadow starts in.
    pub direction: ShadowDirection,
}

impl ShadowPlan {
    pub fn new(config: &Config) -> ShadowPlan {
        ShadowPlan {
            separation_um: config.analysis.lyapunov_separation_um,
            align_cycles: config.analysis.lyapunov_align_cycles,
            blocks: config.analysis.lyapunov_blocks,
            direction: config.analysis.lyapunov_shadow,
        }
    }

    /// (Δr, Δx1 = Δy1 = Δx2 = Δy2) of the shadow's start from the
    /// reference, µm ([`ShadowDirection::offsets`]).
    pub fn start_offsets(&self) -> (f64, f64) {
        self.direction.offsets(self.separation_um)
    }

    /// Averaged cycles per block, for `recorded` recorded cycles.
    pub fn block_cycles(&self, recorded: u64) -> u64 {
        BlockSpread::new(recorded, self.blocks).block_cycles
    }

    /// The cycle in which the shadow starts, for a transient of `transient` cycles.
    pub fn start_cycle(&self, transient: u64) -> u64 {
        transient.saturating_sub(self.align_cycles as u64)
    }
}

/// The shadow of one reference trajectory, when it starts, and its running
/// sum. [`crate::integrate::run`] advances it beside the reference, under the
/// same excitation, from its start cycle on.
#[derive(Clone, Debug, PartialEq)]
pub struct Shadow<T: Real> {
    pub state: State<T>,
    separation: T,
    /// The start's offsets (Δr, Δ of each bearing displacement), µm.
    offsets: (T, T),
    /// The cycle at whose start the shadow is placed d0 from the reference.
    start_cycle: u64,
    /// Σ ln(d/d0) over the averaged renormalisations.
    pub log_sum: f64,
    /// Averaged renormalisations.
    pub cycles: u64,
    /// The spread of the block means.
    pub blocks: BlockSpread,
    /// The shadow left the physical bound (or coincided with the reference):
    /// no estimate.
    pub failed: bool,
}

/// The scaled separation of `a` from `b` (free rotation zeroed).
/// Mirror: `scaled_difference` in shaders/sweep.wgsl.
fn scaled_difference<T: Real>(a: &State<T>, b: &State<T>) -> State<T> {
    let mut d = a - b;
    for i in FREE {
        d[i] = T::zero();
    }
    let scale = T::c(1.0 / std::f64::consts::TAU);
    for i in 6..12 {
        d[i] *= scale;
    }
    d
}

impl<T: Real> Shadow<T> {
    /// The shadow of a run with `transient` then `recorded` cycles, to start
    /// at `plan`'s start cycle; until then its state is zero.
    pub fn new(plan: ShadowPlan, (transient, recorded): (u64, u64)) -> Shadow<T> {
        Shadow {
            state: State::<T>::zeros(),
            separation: T::c(plan.separation_um),
            offsets: {
                let (r, common) = plan.start_offsets();
                (T::c(r), T::c(common))
            },
            start_cycle: plan.start_cycle(transient),
            log_sum: 0.0,
            cycles: 0,
            blocks: BlockSpread::new(recorded, plan.blocks),
            failed: false,
        }
    }

    /// At the start of mesh cycle `cycle`: the state to advance beside
    /// `reference` through it, or None before the start cycle and after a
    /// failure.
    fn start_of_cycle(&mut self, cycle: u64, reference: &State<T>) -> Option<&mut State<T>> {
        if cycle == self.start_cycle {
            self.start(reference);
        }
        (cycle >= self.start_cycle && !self.failed).then_some(&mut self.state)
    }

    /// Places the shadow at `reference` moved by d0 in the plan's direction:
    /// along r, and with the full direction along the common mode too (x1,
    /// y1, x2, y2 each moved alike, so x1 + x2 and y1 + y2 leave zero).
    /// Mirror: the shadow's start in `main` of shaders/sweep.wgsl.
    fn start(&mut self, reference: &State<T>) {
        self.state = *reference;
        let (r, common) = self.offsets;
        self.state[4] += r;
        if common != T::zero() {
            for i in 0..4 {
                self.state[i] += common;
            }
        }
    }

    /// At the end of mesh cycle `cycle`, from the start cycle on: renormalises
    /// against `reference`, averaging when `recording`.
    fn end_of_cycle(&mut self, cycle: u64, reference: &State<T>, recording: bool) {
        if cycle >= self.start_cycle {
            self.renormalise(reference, recording);
        }
    }

    /// After a mesh cycle: measures d, adds ln(d/d0) when `averaging`, and
    /// pulls the shadow back to d0 along the same direction.
    /// Mirror: `renormalise` in shaders/sweep.wgsl.
    pub fn renormalise(&mut self, reference: &State<T>, averaging: bool) {
        if self.failed {
            return;
        }
        let d = scaled_difference(&self.state, reference);
        let distance = d.norm();
        if !(bounded(&self.state) && distance > T::zero() && distance.is_finite()) {
            self.failed = true;
            return;
        }
        if averaging {
            let growth = (distance / self.separation).to_f64().ln();
            self.log_sum += growth;
            self.cycles += 1;
            self.blocks.add(growth, self.cycles);
        }
        let mut pull = d * (self.separation / distance);
        let unscale = T::c(std::f64::consts::TAU);
        for i in 6..12 {
            pull[i] *= unscale;
        }
        self.state = reference + pull;
        for i in FREE {
            self.state[i] = reference[i];
        }
    }

    /// What the shadow accumulated; None when it failed.
    pub fn sums(&self) -> Option<LyapunovSums> {
        (!self.failed).then_some(LyapunovSums {
            log_sum: self.log_sum,
            cycles: self.cycles,
            blocks: self.blocks,
        })
    }

    pub fn estimate(&self, period_s: f64) -> Option<Lyapunov> {
        Lyapunov::from_sums(&self.sums()?, period_s)
    }
}

/// The largest Lyapunov exponent of `config`'s run, averaged over `cycles`
/// mesh cycles after its transient, in f64. None if the reference diverges or
/// the shadow fails.
pub fn largest_lyapunov(config: &Config, cycles: u64) -> Option<Lyapunov> {
    largest_lyapunov_from(config, cycles, &Start::Equilibrium)
}

/// [`largest_lyapunov`] of the trajectory from `start`.
pub fn largest_lyapunov_from(config: &Config, cycles: u64, start: &Start) -> Option<Lyapunov> {
    let p = Params::<f64>::new(config);
    let transient = config.run.transient_cycles as u64;
    let mut shadow = Shadow::new(ShadowPlan::new(config), (transient, cycles));
    run(
        &p,
        member_start(&p, start),
        transient,
        cycles,
        Some(&mut shadow),
        |_| {},
    )
    .ok()?;
    shadow.estimate(p.period_s)
}

/// The run loop advances the shadow beside the reference (`integrate::run`).
impl<T: Real> crate::integrate::Companion<T> for Shadow<T> {
    fn cycle_start(&mut self, cycle: u64, reference: &State<T>) -> Option<&mut State<T>> {
        self.start_of_cycle(cycle, reference)
    }

    fn cycle_end(&mut self, cycle: u64, reference: &State<T>, recording: bool) {
        self.end_of_cycle(cycle, reference, recording)
    }
}

#[cfg(test)]
mod tests {
    use super::BlockSpread;

    #[test]
    fn block_spread_is_the_standard_error_of_the_block_means() {
        // 23 values in blocks of 23 / 4 = 5: four blocks, the last three
        // values in none.
        let values: Vec<f64> = (0..23).map(|i| ((i * 7) % 11) as f64 * 0.1 - 0.3).collect();
        let mut spread = BlockSpread::new(values.len() as u64, 4);
        for (i, &v) in values.iter().enumerate() {
            spread.add(v, i as u64 + 1);
        }
        let means: Vec<f64> = values
            .chunks(5)
            .take(4)
            .map(|c| c.iter().sum::<f64>() / 5.0)
            .collect();
        let mean = means.iter().sum::<f64>() / 4.0;
        let variance = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / 3.0;
        assert_eq!(spread.count(23), 4);
        assert!((spread.mean - mean).abs() < 1e-15);
        let error = spread.standard_error(4);
        assert!((error - (variance / 4.0).sqrt()).abs() < 1e-15, "{error}");
        assert!(error > 0.0);
        assert!(spread.standard_error(1).is_nan());
    }

    #[test]
    fn fewer_cycles_than_blocks_make_blocks_of_one() {
        let spread = BlockSpread::new(3, 10);
        assert_eq!(spread.block_cycles, 1);
        assert_eq!(spread.count(3), 3);
    }
}
