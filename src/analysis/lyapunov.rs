//! Largest Lyapunov exponent by two nearby trajectories (Benettin et al. 1980):
//! a shadow trajectory starts d0 away from the reference, and once per mesh
//! period their separation d in a scaled state is measured, ln(d/d0)
//! accumulated and the shadow pulled back to distance d0 along the same
//! direction. Jacobians are never formed: the backlash and clearance make the
//! vector field non-smooth (DESIGN §3). The shadow starts `align_cycles`
//! before the recording, so that the separation has turned into the most
//! expanding direction before it is averaged.
//!
//! Scaled state: displacements in µm, rates in µm per mesh period divided by
//! 2π (so a motion at the mesh frequency weighs its amplitude in both). The
//! free rigid-body rotation m, m' (which does not feed back into the forces and
//! has a zero exponent) is left out and copied from the reference.
//!
//! Both backends run this: the CPU through [`run_with_shadow`], the GPU kernel
//! through its mirror `renormalise` in shaders/sweep.wgsl.

use crate::integrate::{
    advance_cycle, bounded, initial_state, Diverged, Sample, POSITION_BOUND_UM,
};
use crate::model::backlash::wm_cycle_phase;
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

/// The shadow of one reference trajectory and its running sum.
#[derive(Clone, Debug, PartialEq)]
pub struct Shadow<T: Real> {
    pub state: State<T>,
    separation: T,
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
    /// The shadow of `reference`: r moved by d0 (along the DTE direction).
    pub fn start(reference: &State<T>, separation_um: f64) -> Shadow<T> {
        let mut state = *reference;
        state[4] += T::c(separation_um);
        Shadow {
            state,
            separation: T::c(separation_um),
            log_sum: 0.0,
            cycles: 0,
            failed: false,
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

/// As [`crate::integrate::run`], with a shadow from `plan`'s start cycle whose
/// renormalisations over the recorded cycles are averaged. Returns the final
/// state and the shadow (its estimate is None if it failed).
pub fn run_with_shadow<T: Real>(
    p: &Params<T>,
    start: State<T>,
    transient: u64,
    recorded: u64,
    plan: ShadowPlan,
    mut observe: impl FnMut(Sample<'_, T>),
) -> Result<(State<T>, Shadow<T>), Diverged> {
    let mut state = start;
    let first = plan.start_cycle(transient);
    let mut shadow = Shadow::start(&state, plan.separation_um);
    let mut phases = Vec::with_capacity(p.wm_wavenumber.len());
    for cycle in 0..transient + recorded {
        wm_cycle_phase(cycle, p, &mut phases);
        let recording = cycle >= transient;
        let mut observer = |step, state: &State<T>, snapshot: &_| {
            if recording {
                observe(Sample {
                    cycle,
                    step,
                    state,
                    snapshot,
                });
            }
        };
        if cycle == first {
            shadow = Shadow::start(&state, plan.separation_um);
        }
        if cycle >= first && !shadow.failed {
            advance_cycle(
                &mut [&mut state, &mut shadow.state],
                &phases,
                p,
                &mut observer,
            );
        } else {
            advance_cycle(&mut [&mut state], &phases, p, &mut observer);
        }
        if !bounded(&state) {
            return Err(Diverged {
                cycle,
                bound_um: POSITION_BOUND_UM,
            });
        }
        if cycle >= first {
            shadow.renormalise(&state, recording);
        }
    }
    Ok((state, shadow))
}

/// The largest Lyapunov exponent of `config`'s run, averaged over `cycles`
/// mesh cycles after its transient, in f64. None if the reference diverges or
/// the shadow fails.
pub fn largest_lyapunov(config: &Config, cycles: u64) -> Option<Lyapunov> {
    let p = Params::<f64>::new(config);
    let transient = config.run.transient_cycles as u64;
    let plan = ShadowPlan::new(config);
    let (_, shadow) =
        run_with_shadow(&p, initial_state(&p), transient, cycles, plan, |_| {}).ok()?;
    shadow.estimate(p.period_s)
}
