//! One RK4 step of the improved model on the CPU reference (f64 and f32), at the
//! defaults (8000 rpm, 128 steps per mesh period, Xu friction, roll WM argument),
//! from a state on the attractor. Figure of merit: ns per step, i.e. 1e9 / ns
//! member-steps per second on one core. `GEARSWEEP_BENCH_QUICK=1` shortens it.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use gearsweep::integrate::{initial_state, rk4_step, run, step_excitation, StepExcitation};
use gearsweep::model::backlash::wm_cycle_phase;
use gearsweep::model::{excitation, Config, Params, Real, State, Variant};

fn on_attractor<T: Real>(p: &Params<T>) -> State<T> {
    run(p, initial_state(p), 200, 0, None, |_| {}).expect("the default run is bounded")
}

fn bench_precision<T: Real>(c: &mut Criterion, name: &str) {
    let mut config = Config::default();
    config.run.model = Variant::Improved;
    config.validate().expect("defaults are valid");
    let p = Params::<T>::new(&config);
    let start = on_attractor(&p);
    let mut phases = Vec::new();
    wm_cycle_phase(200, &p, &mut phases);
    c.bench_function(&format!("rk4_step/improved/{name}"), |b| {
        let mut state = start;
        let mut step = 0u32;
        let mut start_ex = step_excitation(0, &phases, &p).start;
        b.iter(|| {
            // As the run loop does: the start excitation is the previous step's end,
            // so each step evaluates two new excitations.
            let at = |offset: f64| T::c((step as f64 + offset) / p.steps_per_cycle as f64);
            let ex = StepExcitation {
                start: start_ex,
                mid: excitation(at(0.5), &phases, &p),
                end: excitation(at(1.0), &phases, &p),
            };
            start_ex = ex.end;
            state = rk4_step(black_box(&state), ex.stages(), &p).0;
            step = (step + 1) % p.steps_per_cycle;
            if step == 0 {
                state = start;
            }
        })
    });
}

fn rk4(c: &mut Criterion) {
    println!("backend: cpu reference, one core (no GPU adapter involved)");
    bench_precision::<f64>(c, "f64");
    bench_precision::<f32>(c, "f32");
}

fn configured() -> Criterion {
    let quick = std::env::var("GEARSWEEP_BENCH_QUICK").is_ok();
    let (warm, measure) = if quick { (0.2, 0.5) } else { (1.0, 5.0) };
    Criterion::default()
        .warm_up_time(Duration::from_secs_f64(warm))
        .measurement_time(Duration::from_secs_f64(measure))
}

criterion_group! { name = benches; config = configured(); targets = rk4 }
criterion_main!(benches);
