//! Tests of `paper::observe`: each measure read off made-up evidence.

use super::*;
use crate::paper::statements::STATEMENTS;

const MODELS: [Variant; 3] = [Variant::Traditional, Variant::Compared, Variant::Improved];

fn row(model: Variant, speed: f64, chaotic: bool) -> SweepRow {
    SweepRow {
        point: AxisPoint {
            model,
            value: speed,
            shares: if speed < 2600.0 {
                [1.0, 0.0, 0.0]
            } else {
                [0.9, 0.09, 0.01]
            },
            class: if chaotic {
                ResponseClass::Chaotic
            } else {
                ResponseClass::Periodic(1)
            },
        },
        ldmf: 2.0,
        dte_pp_um: 40.0,
        dte_rate_pp_m_per_s: 0.5,
        alpha_pp_deg: 0.01,
    }
}

fn single(model: Variant, lle: f64) -> SingleRun {
    SingleRun {
        model,
        class: ResponseClass::QuasiPeriodic,
        poincare_distinct: 200,
        poincare_spread_um: 1.0,
        spread_resolvable: true,
        dte_pp_um: 40.0,
        alpha_pp_deg: 0.01,
        lyapunov: Some(Lyapunov {
            per_cycle: lle / 1000.0,
            per_second: lle,
            cycles: 200,
            error_per_cycle: f64::NAN,
            error_per_second: f64::NAN,
            blocks: 0,
        }),
    }
}

#[test]
fn every_statement_is_measured_and_scored_from_its_figures_runs() {
    let rows: Vec<SweepRow> = MODELS
        .iter()
        .flat_map(|&m| (0..50).map(move |k| row(m, 2000.0 + 260.0 * k as f64, k % 3 == 1)))
        .collect();
    let fig5 = MODELS.map(|m| single(m, -20.0));
    let dims = [
        single(Variant::Improved, -2.0),
        single(Variant::Improved, 4.0),
        single(Variant::Improved, 5.0),
    ];
    let ras = dims;
    let sweep = Fig4Sweep {
        rows: &rows,
        speed_step_rpm: 20.0,
        chaos_lle_per_cycle: 0.01,
    };
    let evidence = [
        Evidence::Fig4(sweep),
        Evidence::Fig5(&fig5),
        Evidence::Fig6(&dims),
        Evidence::Fig7(&ras),
        Evidence::Figs6And7 {
            dims: &dims,
            ras: &ras,
        },
    ];
    let all: Vec<Claim> = evidence
        .iter()
        .flat_map(|e| claims(e).expect("every statement scores"))
        .collect();
    let ids: Vec<&str> = all.iter().map(|c| c.id.as_str()).collect();
    let table: Vec<&str> = STATEMENTS.iter().map(|s| s.id).collect();
    assert_eq!(ids, table);
    // Onsets at 2260 rpm for every model: the 3340 rpm of the paper is
    // more than two 20 rpm steps away; the last window, 14220–14740 rpm,
    // is not within them of 14160–14480 rpm.
    let onset = &all[2];
    assert_eq!(onset.ours, "2260 rpm");
    assert_eq!(onset.verdict, Verdict::NotReproduced);
    assert!(onset.reason.contains("-1080 rpm"), "{}", onset.reason);
    let window = all
        .iter()
        .find(|c| c.id == "fig4.high_window.improved")
        .expect("row");
    assert_eq!(window.verdict, Verdict::SameTrend);
    assert!(observe(&STATEMENTS[0], &evidence[1]).is_none());
    assert_eq!(
        claims(&Evidence::Fig5(&fig5[..1])),
        Err(PaperError::Unmeasured {
            id: "fig5.compared_more_dispersed"
        })
    );
}

#[test]
fn thousands_are_separated() {
    assert_eq!(thousands(13000.0), "13,000");
    assert_eq!(thousands(999.0), "999");
    assert_eq!(thousands(1234567.5), "1,234,567.5");
}

#[test]
fn a_diverged_members_nan_statistics_stay_out_of_the_means() {
    assert_eq!(mean([1.0, f64::NAN, 3.0].into_iter()), 2.0);
    assert_eq!(mean([f64::NAN].into_iter()), 0.0);
}
