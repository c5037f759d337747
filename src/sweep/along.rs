//! Landmarks along one sweep axis, per model: where chaos sets in, up to where
//! the teeth never leave the drive flank (100 % tooth-surface contact), where
//! back contact first appears, and where chaos returns after a window. Each is
//! read in ascending axis value, whatever order the points come in; `sweep`
//! prints them and `paper` scores the paper's Fig. 4 landmarks with them
//! (the axis is speed in rpm there, but nothing here assumes it).

use crate::analysis::classify::ResponseClass;
use crate::model::Variant;

/// One member as the landmarks need it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisPoint {
    pub model: Variant,
    /// The member's value on the swept axis (rpm, µm Ra or D).
    pub value: f64,
    /// Shares of recorded steps in tooth-surface contact, separation, back contact.
    pub shares: [f64; 3],
    pub class: ResponseClass,
}

impl AxisPoint {
    /// The member `analysed` at its value on `axis`.
    pub fn of(analysed: &super::Analysed, axis: super::SweepAxis) -> AxisPoint {
        let record = &analysed.record;
        AxisPoint {
            model: record.spec.model,
            value: axis.value(&record.spec),
            shares: record.shares(),
            class: analysed.analysis.metrics.class,
        }
    }
}

/// The points of a sweep along `axis`, collected as a pipeline sink.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisPoints {
    pub axis: super::SweepAxis,
    pub points: Vec<AxisPoint>,
}

impl AxisPoints {
    pub fn new(axis: super::SweepAxis) -> AxisPoints {
        AxisPoints {
            axis,
            points: Vec::new(),
        }
    }
}

impl super::Sink for AxisPoints {
    fn accept(&mut self, members: &[super::Analysed]) -> Result<(), super::SweepError> {
        self.points
            .extend(members.iter().map(|m| AxisPoint::of(m, self.axis)));
        Ok(())
    }
}

/// The points of `model` in ascending value (a stable sort: equal values keep
/// their order).
pub fn ascending(points: &[AxisPoint], model: Variant) -> Vec<&AxisPoint> {
    let mut out: Vec<&AxisPoint> = points.iter().filter(|p| p.model == model).collect();
    out.sort_by(|a, b| a.value.total_cmp(&b.value));
    out
}

/// The first value classed chaotic; `None` when no point of `model` is.
pub fn chaos_onset(points: &[AxisPoint], model: Variant) -> Option<f64> {
    ascending(points, model)
        .iter()
        .find(|p| p.class == ResponseClass::Chaotic)
        .map(|p| p.value)
}

/// How far 100 % tooth-surface contact reaches from the first value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FullSurface {
    /// Contact is already lost at the first value.
    NotAtFirst,
    /// Full contact from the first value up to this one; lost at the next.
    UpTo(f64),
    /// Full contact at every value; this is the last.
    WholeAxis(f64),
}

impl FullSurface {
    /// The last value of the run of full contact from the first value, if any
    /// (the axis's last value for [`FullSurface::WholeAxis`]).
    pub fn last_full(self) -> Option<f64> {
        match self {
            FullSurface::NotAtFirst => None,
            FullSurface::UpTo(v) | FullSurface::WholeAxis(v) => Some(v),
        }
    }
}

/// The run of 100 % tooth-surface contact (share 1) from the first value of
/// `model`; `None` when there is no point of `model` (a shard without it).
pub fn full_surface_to(points: &[AxisPoint], model: Variant) -> Option<FullSurface> {
    let along = ascending(points, model);
    let last = along.last()?;
    Some(match along.iter().position(|p| p.shares[0] < 1.0) {
        Some(0) => FullSurface::NotAtFirst,
        Some(lost) => FullSurface::UpTo(along[lost - 1].value),
        None => FullSurface::WholeAxis(last.value),
    })
}

/// Where back contact first appears, and its share of the steps there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BackContact {
    pub value: f64,
    pub share: f64,
}

/// The first value of `model` with any back contact (share > 0).
pub fn first_back_contact(points: &[AxisPoint], model: Variant) -> Option<BackContact> {
    ascending(points, model)
        .iter()
        .find(|p| p.shares[2] > 0.0)
        .map(|p| BackContact {
            value: p.value,
            share: p.shares[2],
        })
}

/// A non-chaotic window between two chaotic stretches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChaosWindow {
    /// The first non-chaotic value after chaos.
    pub from: f64,
    /// The first chaotic value after the window.
    pub chaos_again: f64,
}

/// Among the values ≥ `above`: the last window that leaves chaos and returns
/// to it (chaotic → non-chaotic … → chaotic), if any.
pub fn return_to_chaos(points: &[AxisPoint], model: Variant, above: f64) -> Option<ChaosWindow> {
    let chaotic = |p: &AxisPoint| p.class == ResponseClass::Chaotic;
    let high: Vec<&AxisPoint> = ascending(points, model)
        .into_iter()
        .filter(|p| p.value >= above)
        .collect();
    let mut window_start = None;
    let mut window = None;
    for pair in high.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if chaotic(a) && !chaotic(b) {
            window_start = Some(b.value);
        }
        if !chaotic(a) && chaotic(b) {
            if let Some(from) = window_start {
                window = Some(ChaosWindow {
                    from,
                    chaos_again: b.value,
                });
            }
        }
    }
    window
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const M: Variant = Variant::Improved;

    fn point(value: f64, surface: f64, back: f64, class: ResponseClass) -> AxisPoint {
        AxisPoint {
            model: M,
            value,
            shares: [surface, 1.0 - surface - back, back],
            class,
        }
    }

    fn periodic(value: f64) -> AxisPoint {
        point(value, 1.0, 0.0, ResponseClass::Periodic(1))
    }

    fn chaotic(value: f64) -> AxisPoint {
        point(value, 0.9, 0.01, ResponseClass::Chaotic)
    }

    #[test]
    fn onset_is_the_lowest_chaotic_value_of_the_model() {
        let mut points = vec![chaotic(5.0), periodic(1.0), chaotic(3.0), periodic(4.0)];
        points.push(AxisPoint {
            model: Variant::Compared,
            ..chaotic(0.5)
        });
        assert_eq!(chaos_onset(&points, M), Some(3.0));
        assert_eq!(chaos_onset(&points, Variant::Compared), Some(0.5));
        assert_eq!(chaos_onset(&points, Variant::Traditional), None);
        assert_eq!(chaos_onset(&[periodic(1.0)], M), None);
    }

    #[test]
    fn full_surface_tells_not_at_first_from_up_to_from_whole_axis() {
        let lost_at_3 = [periodic(2.0), chaotic(3.0), periodic(1.0), periodic(4.0)];
        assert_eq!(full_surface_to(&lost_at_3, M), Some(FullSurface::UpTo(2.0)));
        assert_eq!(FullSurface::UpTo(2.0).last_full(), Some(2.0));
        let lost_at_1 = [periodic(2.0), chaotic(1.0)];
        assert_eq!(
            full_surface_to(&lost_at_1, M),
            Some(FullSurface::NotAtFirst)
        );
        assert_eq!(FullSurface::NotAtFirst.last_full(), None);
        let never_lost = [periodic(2.0), periodic(1.0)];
        assert_eq!(
            full_surface_to(&never_lost, M),
            Some(FullSurface::WholeAxis(2.0))
        );
        assert_eq!(FullSurface::WholeAxis(2.0).last_full(), Some(2.0));
        assert_eq!(full_surface_to(&[], M), None);
        assert_eq!(full_surface_to(&never_lost, Variant::Compared), None);
    }

    #[test]
    fn first_back_contact_gives_the_lowest_value_and_its_share() {
        let points = [
            point(3.0, 0.9, 0.02, ResponseClass::QuasiPeriodic),
            periodic(1.0),
            point(2.0, 0.99, 0.001, ResponseClass::Periodic(2)),
        ];
        assert_eq!(
            first_back_contact(&points, M),
            Some(BackContact {
                value: 2.0,
                share: 0.001
            })
        );
        assert_eq!(first_back_contact(&[periodic(1.0)], M), None);
    }

    #[test]
    fn return_to_chaos_is_the_last_window_above_the_threshold() {
        let points = [
            chaotic(1.0),
            periodic(2.0),
            chaotic(3.0),
            chaotic(10.0),
            periodic(11.0),
            periodic(12.0),
            chaotic(13.0),
            periodic(14.0),
        ];
        assert_eq!(
            return_to_chaos(&points, M, 10.0),
            Some(ChaosWindow {
                from: 11.0,
                chaos_again: 13.0
            })
        );
        assert_eq!(
            return_to_chaos(&points, M, 0.0),
            Some(ChaosWindow {
                from: 11.0,
                chaos_again: 13.0
            })
        );
        // A window that starts below the threshold does not count.
        assert_eq!(return_to_chaos(&points, M, 11.0), None);
        assert_eq!(return_to_chaos(&points, M, 12.0), None);
    }

    fn class_of(code: u8) -> ResponseClass {
        match code % 4 {
            0 => ResponseClass::Chaotic,
            1 => ResponseClass::QuasiPeriodic,
            2 => ResponseClass::Periodic(1),
            _ => ResponseClass::Periodic(3),
        }
    }

    /// Points at distinct values 0, 10, 20, … with arbitrary shares and classes.
    fn axis() -> impl Strategy<Value = Vec<AxisPoint>> {
        prop::collection::vec((0u8..4, 0u8..3, 0u8..3), 0..24).prop_map(|specs| {
            specs
                .into_iter()
                .enumerate()
                .map(|(i, (class, surface, back))| {
                    let surface: f64 = [1.0, 0.99, 0.5][surface as usize];
                    let back = [0.0_f64, 0.0, 1e-4][back as usize].min(1.0 - surface);
                    point(10.0 * i as f64, surface, back, class_of(class))
                })
                .collect()
        })
    }

    proptest! {
        #[test]
        fn landmarks_do_not_depend_on_the_input_order(
            points in axis(),
            order in prop::collection::vec(any::<u32>(), 24),
        ) {
            let mut shuffled: Vec<(u32, AxisPoint)> =
                points.iter().copied().zip(order).map(|(p, k)| (k, p)).collect();
            shuffled.sort_by_key(|(k, _)| *k);
            let shuffled: Vec<AxisPoint> = shuffled.into_iter().map(|(_, p)| p).collect();
            prop_assert_eq!(chaos_onset(&points, M), chaos_onset(&shuffled, M));
            prop_assert_eq!(full_surface_to(&points, M), full_surface_to(&shuffled, M));
            prop_assert_eq!(first_back_contact(&points, M), first_back_contact(&shuffled, M));
            prop_assert_eq!(return_to_chaos(&points, M, 50.0), return_to_chaos(&shuffled, M, 50.0));
        }

        #[test]
        fn onset_is_the_first_chaotic_value_in_ascending_order(points in axis()) {
            let first = points.iter().find(|p| p.class == ResponseClass::Chaotic).map(|p| p.value);
            prop_assert_eq!(chaos_onset(&points, M), first);
            // Nothing below the onset is chaotic.
            if let Some(onset) = first {
                prop_assert!(points.iter().filter(|p| p.value < onset).all(|p| p.class != ResponseClass::Chaotic));
            }
        }

        #[test]
        fn full_surface_holds_up_to_its_value_and_not_at_the_next(points in axis()) {
            let full = |p: &AxisPoint| p.shares[0] >= 1.0;
            match full_surface_to(&points, M) {
                None => prop_assert!(points.is_empty()),
                Some(FullSurface::NotAtFirst) => prop_assert!(points.first().is_some_and(|p| !full(p))),
                Some(FullSurface::UpTo(v)) => {
                    prop_assert!(points.iter().filter(|p| p.value <= v).all(full));
                    let next = points.iter().find(|p| p.value > v);
                    prop_assert!(next.is_some_and(|p| !full(p)));
                }
                Some(FullSurface::WholeAxis(v)) => {
                    prop_assert!(points.iter().all(full));
                    prop_assert_eq!(Some(v), points.last().map(|p| p.value));
                }
            }
        }

        #[test]
        fn first_back_contact_has_no_back_contact_below_it(points in axis()) {
            match first_back_contact(&points, M) {
                Some(back) => {
                    prop_assert!(back.share > 0.0);
                    prop_assert!(points.iter().filter(|p| p.value < back.value).all(|p| p.shares[2] == 0.0));
                }
                None => prop_assert!(points.iter().all(|p| p.shares[2] == 0.0)),
            }
        }
    }
}
