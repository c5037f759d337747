//! Listed parameter points: a grid whose points are given one by one (each a
//! value of every axis) rather than the product of its axes. The axes hold
//! each key's values; a point is its position on every axis, so a member's
//! configuration, its record (`axis_values`) and the file's grid are made as
//! for a product grid. Models and starts multiply the points as they do a
//! product; continuation, which follows one axis, is not offered.

use super::grid::{with_context, Axis, Grid};
use super::starts::{Branches, Starts};
use crate::model::{Config, InvalidParameter, ModelError, Variant};

impl Grid {
    /// A grid of the parameter points `points`, each its position on every
    /// one of `axes` (in their order). Every axis value must be some point's,
    /// no point may be given twice, and each point's configuration is
    /// validated (not the product's: a combination no point names never
    /// runs).
    pub fn with_points(
        models: Vec<Variant>,
        axes: Vec<Axis>,
        points: Vec<Vec<usize>>,
        starts: Starts,
        base: &Config,
    ) -> Result<Grid, ModelError> {
        let refused = |value: String, why: String| -> ModelError {
            InvalidParameter::refused("points", value, why).into()
        };
        if points.is_empty() {
            return Err(InvalidParameter::new("points", "[]", "at least one point").into());
        }
        let mut seen = std::collections::HashSet::with_capacity(points.len());
        for (i, point) in points.iter().enumerate() {
            if point.len() != axes.len() || point.iter().zip(&axes).any(|(&p, a)| p >= a.len()) {
                return Err(refused(
                    format!("point {i}"),
                    format!("a point gives one value of each of the {} axes", axes.len()),
                ));
            }
            if !seen.insert(point.clone()) {
                return Err(refused(
                    format!("point {i}"),
                    "this point is given twice: give each point once".to_string(),
                ));
            }
        }
        for (slot, axis) in axes.iter().enumerate() {
            if let Some(unused) = (0..axis.len()).find(|&v| points.iter().all(|p| p[slot] != v)) {
                return Err(refused(
                    axis.text(unused),
                    format!("no point has this value of {}", axis.key.name),
                ));
            }
        }
        Grid::assemble(models, axes, Branches::One, starts, Some(points), base)
    }

    /// Each listed point's configuration on `base`, validated.
    pub(super) fn validate_listed(&self, base: &Config) -> Result<(), ModelError> {
        for point in 0..self.points() {
            let positions = self.point_positions(point);
            let mut c = base.clone();
            for (axis, &position) in self.axes.iter().zip(&positions) {
                axis.apply(&mut c, position)?;
            }
            c.validate().map_err(|ModelError::InvalidParameter(p)| {
                with_context(p, &self.point_text(&positions))
            })?;
        }
        Ok(())
    }
}

/// The points as the file's grid records them: each point's positions
/// joined by `,`, the points by `;`.
pub fn describe(points: &[Vec<usize>]) -> String {
    points
        .iter()
        .map(|p| p.iter().map(usize::to_string).collect::<Vec<_>>().join(","))
        .collect::<Vec<_>>()
        .join(";")
}

/// [`describe`]'s text read back.
pub fn parse(text: &str) -> Result<Vec<Vec<usize>>, ModelError> {
    text.split(';')
        .map(|point| {
            point
                .split(',')
                .filter(|p| !p.is_empty())
                .map(|p| {
                    p.trim().parse::<usize>().map_err(|_| {
                        InvalidParameter::new("points", text, "positions as 0,1;1,0;…").into()
                    })
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::keys;

    fn speed_and_ra() -> Vec<Axis> {
        vec![
            Axis::numbers(keys::SPEED, vec![2000.0, 3000.0]),
            Axis::numbers(&keys::RA, vec![0.6, 0.8, 1.0]),
        ]
    }

    #[test]
    fn listed_points_run_only_themselves_in_model_point_start_order() {
        let base = Config::default();
        let points = vec![vec![1, 0], vec![0, 2], vec![0, 1]];
        let grid = Grid::with_points(
            vec![Variant::Traditional, Variant::Improved],
            speed_and_ra(),
            points,
            Starts::Equilibrium,
            &base,
        )
        .expect("grid");
        assert_eq!(grid.len(), 6);
        let members: Vec<(Variant, f64, f64)> = (0..6)
            .map(|i| {
                let m = grid.member(i);
                (m.model, m.speed_rpm, m.ra_um)
            })
            .collect();
        assert_eq!(members[0], (Variant::Traditional, 3000.0, 0.6));
        assert_eq!(members[1], (Variant::Traditional, 2000.0, 1.0));
        assert_eq!(members[5], (Variant::Improved, 2000.0, 0.8));
        assert_eq!(grid.member(2).coords[..2], [2000.0, 0.8]);
        // The file's description reads back to the same grid.
        let back = Grid::from_description(grid.models.clone(), &grid.describe(), &base)
            .expect("read back");
        assert_eq!(back, grid);
    }

    #[test]
    fn a_point_given_twice_a_short_point_or_an_unused_value_is_refused() {
        let base = Config::default();
        let make = |points: Vec<Vec<usize>>| {
            Grid::with_points(
                vec![Variant::Traditional],
                speed_and_ra(),
                points,
                Starts::Equilibrium,
                &base,
            )
            .map_err(|e| e.to_string())
        };
        let twice = make(vec![vec![0, 0], vec![1, 1], vec![0, 2], vec![0, 0]]).unwrap_err();
        assert!(
            twice.contains("points") && twice.contains("twice"),
            "{twice}"
        );
        let short = make(vec![vec![0]]).unwrap_err();
        assert!(short.contains("one value of each of the 2 axes"), "{short}");
        let unused = make(vec![vec![0, 0], vec![1, 1]]).unwrap_err();
        assert!(
            unused.contains("no point has this value of surface.ra_um"),
            "{unused}"
        );
        assert!(make(Vec::new()).unwrap_err().contains("at least one point"));
    }

    #[test]
    fn only_the_listed_points_are_validated() {
        // A pressure angle of 14° takes an addendum coefficient of 0.8 but
        // not 1.2 (the contact ratio leaves 1..2), 25° takes 1.2: the
        // product is refused, the two points that hold are run.
        let base = Config::default();
        let key = |name| keys::key(name).expect("a key");
        let axes = vec![
            Axis::numbers(key("gear.pressure_angle_deg"), vec![14.0, 25.0]),
            Axis::numbers(key("gear.addendum_coefficient"), vec![0.8, 1.2]),
        ];
        let models = vec![Variant::Traditional];
        assert!(Grid::new(models.clone(), axes.clone(), &base).is_err());
        let grid = Grid::with_points(
            models.clone(),
            axes.clone(),
            vec![vec![0, 0], vec![1, 1]],
            Starts::Equilibrium,
            &base,
        )
        .expect("the listed points hold");
        assert_eq!(grid.len(), 2);
        let bad = Grid::with_points(
            models,
            axes,
            vec![vec![0, 0], vec![1, 1], vec![0, 1]],
            Starts::Equilibrium,
            &base,
        )
        .unwrap_err()
        .to_string();
        assert!(bad.contains("contact ratio"), "{bad}");
        assert!(bad.contains("gear.pressure_angle_deg = 14"), "{bad}");
    }
}
