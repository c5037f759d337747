//! The contacts of a periodic orbit over one period, and the speeds along a
//! branch where a contact appears or vanishes (grazing), located by
//! bisection on the gap (docs/MODEL.md, "Periodic orbits and their
//! stability").
//!
//! From the orbit's section state the period is integrated again (the run's
//! fixed-step RK4, f64 on the host: n × N steps, nothing beside the batches
//! of the shooting) and at every step, before it is taken:
//! ```text
//! tooth surface   q − b1          > 0: in contact (Eq. 19, Eq. 13 halved)
//! back side       −(q + b1)       > 0: in contact
//! bearing k       |δ_k| − b       > 0: the journal on its race (Eq. 22),
//!                                   δ_k = x1, y1, x2, y2
//! ```
//! all in µm. The smallest and largest of each over the steps say which
//! contacts the orbit makes: 100 % tooth-surface meshing while
//! min(q − b1) > 0, a back contact once max(−(q + b1)) > 0, a bearing always on its race
//! while min(|δ| − b) > 0 and sometimes once max(|δ| − b) > 0. Each of those
//! extremes (two per contact type, per bearing coordinate) crosses zero where a contact type appears
//! or vanishes along the branch: a grazing of the orbit with a switching
//! surface. Between two branch points where one changes sign the speed is
//! bisected (the orbit shot at the middle from both ends' orbits, as
//! `locate` does) until the bracket is `width` rpm wide.

use serde::Serialize;

use super::continuation::{Branch, BranchEvent};
use super::{shoot_newton, OrbitError, Seed, ShootingOptions};
use crate::model::{Config, Params, State, STATE_DIM};
use crate::sweep::Backend;

/// The bearing coordinates, in the state's order.
pub const BEARINGS: [&str; 4] = ["x1", "y1", "x2", "y2"];

/// The extremes of an orbit's contact margins over its steps, µm (a margin
/// > 0 where that contact is made).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Contacts {
    /// min and max of q − b1 (tooth surface).
    pub surface_um: (f64, f64),
    /// min and max of −(q + b1) (back side).
    pub back_um: (f64, f64),
    /// min and max of |δ| − b per bearing coordinate x1, y1, x2, y2.
    pub bearing_um: [(f64, f64); 4],
    /// Steps looked at (n × N).
    pub steps: u32,
}

impl Contacts {
    /// The smallest tooth-surface gap: how far q comes down to b1 (negative
    /// where the teeth separate at some step).
    pub fn surface_gap_um(&self) -> f64 {
        self.surface_um.0
    }

    /// The smallest back gap: q + b1 at its smallest (negative where the
    /// backs touch).
    pub fn back_gap_um(&self) -> f64 {
        -self.back_um.1
    }

    /// The smallest bearing gap b − |δ| over the four coordinates (negative
    /// where a journal is on its race at some step).
    pub fn bearing_gap_um(&self) -> f64 {
        self.bearing_um
            .iter()
            .map(|&(_, high)| -high)
            .fold(f64::INFINITY, f64::min)
    }

    /// The signed margins whose zero crossings are grazings, with what holds
    /// where each is positive.
    pub fn margins(&self) -> Vec<(String, f64)> {
        let mut out = vec![
            ("100 % tooth-surface meshing".to_string(), self.surface_um.0),
            ("tooth-surface contact".to_string(), self.surface_um.1),
            ("back contact".to_string(), self.back_um.1),
        ];
        for (name, &(low, high)) in BEARINGS.iter().zip(&self.bearing_um) {
            out.push((format!("bearing {name} on its race at every step"), low));
            out.push((format!("bearing {name} contact"), high));
        }
        out
    }
}

/// The contacts of the period-`period` orbit of `config` through section
/// state `state`; None where the integration diverged.
pub fn orbit_contacts(config: &Config, period: u32, state: &[f64; STATE_DIM]) -> Option<Contacts> {
    let p = Params::<f64>::new(config);
    let b = p.clearance_half_um;
    let start = State::<f64>::from_column_slice(state);
    let mut c = Contacts {
        surface_um: (f64::INFINITY, f64::NEG_INFINITY),
        back_um: (f64::INFINITY, f64::NEG_INFINITY),
        bearing_um: [(f64::INFINITY, f64::NEG_INFINITY); 4],
        steps: 0,
    };
    let widen = |range: &mut (f64, f64), v: f64| {
        range.0 = range.0.min(v);
        range.1 = range.1.max(v);
    };
    crate::integrate::run(&p, start, 0, u64::from(period), None, |s| {
        let (q, b1) = (s.snapshot.dte_um, s.snapshot.backlash_half_um);
        widen(&mut c.surface_um, q - b1);
        widen(&mut c.back_um, -(q + b1));
        for (k, range) in c.bearing_um.iter_mut().enumerate() {
            widen(range, s.state[k].abs() - b);
        }
        c.steps += 1;
    })
    .ok()?;
    Some(c)
}

/// The contacts of every point of every branch (`configs` gives each
/// model's configuration; the speed is set per point).
pub fn branch_contacts(branches: &mut [Branch], configs: &[Config]) {
    for b in branches.iter_mut() {
        let Some(config) = configs.iter().find(|c| c.run.model.name() == b.model) else {
            continue;
        };
        for point in b.points.iter_mut() {
            let mut at = config.clone();
            at.run.speed_rpm = point.speed_rpm;
            point.contacts = orbit_contacts(&at, b.period, &point.state);
        }
    }
}

/// One grazing under bisection.
struct Bracket {
    branch: usize,
    between: (usize, usize),
    margin: usize,
    name: String,
    config: Config,
    /// (speed, orbit state, margin) at each end, lower speed first.
    low: (f64, [f64; STATE_DIM], f64),
    high: (f64, [f64; STATE_DIM], f64),
    bisections: u32,
    stopped: Option<String>,
}

/// Locates, to `width` rpm, every sign change of a contact margin between
/// neighbouring points of each branch (whose points carry their contacts),
/// and adds each as an event "grazing: …" to its branch, in the order of
/// the points. A pair of points with a fold between them (the speed not
/// monotone) is reported at the midpoint, not bisected.
pub fn locate_grazings(
    backend: &mut dyn Backend,
    branches: &mut [Branch],
    configs: &[Config],
    options: &ShootingOptions,
    width: f64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(), OrbitError> {
    let mut brackets = Vec::new();
    for (bi, b) in branches.iter().enumerate() {
        let Some(config) = configs.iter().find(|c| c.run.model.name() == b.model) else {
            continue;
        };
        for i in 1..b.points.len() {
            let (pa, pb) = (&b.points[i - 1], &b.points[i]);
            let (Some(ca), Some(cb)) = (pa.contacts, pb.contacts) else {
                continue;
            };
            for (m, ((name, va), (_, vb))) in ca.margins().into_iter().zip(cb.margins()).enumerate()
            {
                if (va > 0.0) == (vb > 0.0) {
                    continue;
                }
                let (a, z) = ((pa.speed_rpm, pa.state, va), (pb.speed_rpm, pb.state, vb));
                let (low, high) = if a.0 <= z.0 { (a, z) } else { (z, a) };
                brackets.push(Bracket {
                    branch: bi,
                    between: (i - 1, i),
                    margin: m,
                    name,
                    config: config.clone(),
                    low,
                    high,
                    bisections: 0,
                    stopped: fold_between(b, i).then(|| "a fold lies between the points".into()),
                });
            }
        }
    }
    let periods: Vec<u32> = branches.iter().map(|b| b.period).collect();
    bisect(backend, &mut brackets, periods, options, width, progress)?;
    for k in brackets {
        let present = if k.high.2 > 0.0 { "above" } else { "below" };
        let mut kind = format!("grazing: {}, present {present}", k.name);
        match &k.stopped {
            Some(why) => kind.push_str(&format!(" (not located: {why})")),
            None => kind.push_str(&format!(" (located to {width} rpm)")),
        }
        let branch = &mut branches[k.branch];
        branch.events.push(BranchEvent {
            kind,
            speed_rpm: 0.5 * (k.low.0 + k.high.0),
            between: k.between,
        });
    }
    for b in branches.iter_mut() {
        b.events.sort_by_key(|e| e.between);
    }
    Ok(())
}

/// Whether the speed turns between points i − 1 and i of `b` (a fold
/// event lies there).
fn fold_between(b: &Branch, i: usize) -> bool {
    b.events
        .iter()
        .any(|e| e.kind == "fold" && e.between == (i - 1, i))
}

/// Bisection rounds: every open bracket's middle speed shot from both
/// ends' orbits, one batch per period, until each is `width` wide or stops.
fn bisect(
    backend: &mut dyn Backend,
    brackets: &mut [Bracket],
    periods: Vec<u32>,
    options: &ShootingOptions,
    width: f64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(), OrbitError> {
    loop {
        let open: Vec<usize> = (0..brackets.len())
            .filter(|&i| {
                brackets[i].stopped.is_none() && brackets[i].high.0 - brackets[i].low.0 > width
            })
            .collect();
        if open.is_empty() {
            return Ok(());
        }
        let distinct: std::collections::BTreeSet<u32> =
            open.iter().map(|&i| periods[brackets[i].branch]).collect();
        for period in distinct {
            let chosen: Vec<usize> = open
                .iter()
                .copied()
                .filter(|&i| periods[brackets[i].branch] == period)
                .collect();
            let seeds: Vec<Seed> = chosen
                .iter()
                .flat_map(|&i| {
                    let k = &brackets[i];
                    let mut config = k.config.clone();
                    config.run.speed_rpm = 0.5 * (k.low.0 + k.high.0);
                    [k.low.1, k.high.1].map(|state| Seed {
                        config: config.clone(),
                        state,
                    })
                })
                .collect();
            let shooting = ShootingOptions {
                periods: vec![period],
                ..options.clone()
            };
            let found = shoot_newton(backend, &seeds, &shooting, progress)?;
            for (n, &i) in chosen.iter().enumerate() {
                let k = &mut brackets[i];
                let middle = seeds[2 * n].config.run.speed_rpm;
                k.bisections += 1;
                let orbit = [&found[2 * n], &found[2 * n + 1]]
                    .into_iter()
                    .find(|o| o.converged);
                let margin = orbit.and_then(|o| {
                    orbit_contacts(&seeds[2 * n].config, period, &o.state)
                        .map(|c| c.margins()[k.margin].1)
                });
                match (orbit, margin) {
                    (Some(o), Some(v)) if (v > 0.0) == (k.low.2 > 0.0) => {
                        k.low = (middle, o.state, v)
                    }
                    (Some(o), Some(v)) => k.high = (middle, o.state, v),
                    _ => {
                        let residual = found[2 * n].residual_um.min(found[2 * n + 1].residual_um);
                        k.stopped = Some(format!(
                            "no period-{period} orbit at {middle:.3} rpm from either end's, Newton's residual down to {residual:.1e} µm; bracket {:.3}–{:.3} rpm",
                            k.low.0, k.high.0
                        ))
                    }
                }
            }
        }
    }
}
