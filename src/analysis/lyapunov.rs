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
//! Both backends run this: the CPU through [`crate::integrate::run`] with a
//! [`Shadow`], the GPU kernel through its mirror `renormalise` in
//! shaders/sweep.wgsl.

use crate::integrate::{bounded, initial_state, run};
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
}

impl Lyapunov {
    /// From the sum of ln(d/d0) over `cycles` renormalisations.
    pub fn from_sum(log_sum: f64, cycles: u64, period_s: f64) -> Option<Lyapunov> {
        (cycles > 0 && log_sum.is_finite()).then(|| {
            let per_cycle = log_sum / cycles as f64;
            Lyapunov {
                per_cycle,
                per_second: per_cycle / period_s,
                cycles,
            }
        })
    }
}

/// How the shadow runs: from `config.analysis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowPlan {
    /// d0 in the scaled state, µm.
    pub separation_um: f64,
    /// Cycles before the recording in which the shadow runs without averaging.
    pub align_cycles: u32,
}

impl ShadowPlan {
    pub fn new(config: &Config) -> ShadowPlan {
        ShadowPlan {
            separation_um: config.analysis.lyapunov_separation_um,
            align_cycles: config.analysis.lyapunov_align_cycles,
        }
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
    /// The cycle at whose start the shadow is placed d0 from the reference.
    start_cycle: u64,
    /// Σ ln(d/d0) over the averaged renormalisations.
    pub log_sum: f64,
    /// Averaged renormalisations.
    pub cycles: u64,
    /// The shadow left the physical bound (or coincided with the reference):
    /// no estimate.
    pub failed: bool,
}

/// The scaled separation of `a` from `b` (free rotation zeroed).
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
    /// The shadow of a run with `transient` cycles, to start at `plan`'s start
    /// cycle; until then its state is zero.
    pub fn new(plan: ShadowPlan, transient: u64) -> Shadow<T> {
        Shadow {
            state: State::<T>::zeros(),
            separation: T::c(plan.separation_um),
            start_cycle: plan.start_cycle(transient),
            log_sum: 0.0,
            cycles: 0,
            failed: false,
        }
    }

    /// At the start of mesh cycle `cycle`: the state to advance beside
    /// `reference` through it, or None before the start cycle and after a
    /// failure.
    pub(crate) fn cycle_start(
        &mut self,
        cycle: u64,
        reference: &State<T>,
    ) -> Option<&mut State<T>> {
        if cycle == self.start_cycle {
            self.start(reference);
        }
        (cycle >= self.start_cycle && !self.failed).then_some(&mut self.state)
    }

    /// Places the shadow at `reference` with r moved by d0 (along the DTE
    /// direction). Mirror: the shadow's start in `main` of shaders/sweep.wgsl.
    fn start(&mut self, reference: &State<T>) {
        self.state = *reference;
        self.state[4] += self.separation;
    }

    /// At the end of mesh cycle `cycle`, from the start cycle on: renormalises
    /// against `reference`, averaging when `recording`.
    pub(crate) fn cycle_end(&mut self, cycle: u64, reference: &State<T>, recording: bool) {
        if cycle >= self.start_cycle {
            self.renormalise(reference, recording);
        }
    }

    /// After a mesh cycle: measures d, adds ln(d/d0) when `averaging`, and
    /// pulls the shadow back to d0 along the same direction.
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
            self.log_sum += (distance / self.separation).to_f64().ln();
            self.cycles += 1;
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

    pub fn estimate(&self, period_s: f64) -> Option<Lyapunov> {
        if self.failed {
            return None;
        }
        Lyapunov::from_sum(self.log_sum, self.cycles, period_s)
    }
}

/// The largest Lyapunov exponent of `config`'s run, averaged over `cycles`
/// mesh cycles after its transient, in f64. None if the reference diverges or
/// the shadow fails.
pub fn largest_lyapunov(config: &Config, cycles: u64) -> Option<Lyapunov> {
    let p = Params::<f64>::new(config);
    let transient = config.run.transient_cycles as u64;
    let mut shadow = Shadow::new(ShadowPlan::new(config), transient);
    run(
        &p,
        initial_state(&p),
        transient,
        cycles,
        Some(&mut shadow),
        |_| {},
    )
    .ok()?;
    shadow.estimate(p.period_s)
}
