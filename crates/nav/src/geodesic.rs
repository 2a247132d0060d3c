//! The robot's planning model with the geodesic goal distance of
//! [`NavSettings::geodesic`](crate::NavSettings::geodesic) (beyond the paper, issue 33).

use appraise_gridworld::frontier::wall_distance;
use appraise_gridworld::{CellClass, GoalDistance, OCCUPIED, OccupancyGrid, World};
use appraise_idiom::{GaussianPointModel, IsoGaussian, PlanningModel, Scalar};
use nalgebra::SVector;
use std::sync::Arc;

use crate::settings::{GeodesicSettings, NavSettings};

/// The navigation planning model: the paper's [`GaussianPointModel`] and, under
/// [`NavSettings::geodesic`](crate::NavSettings::geodesic), the goal distance `d(z)` its
/// desirability measures: the geodesic distance field of the goal on the belief map
/// ([`GoalDistance`]), computed once per decision and read with bilinear interpolation between
/// the four surrounding field cells, `d(z) = Σ w_ij(z) D_ij` with weights linear in `z` (so
/// differentiable in `z` almost everywhere, as SVI needs).
#[derive(Clone, Debug)]
pub struct NavPlanning {
    /// The paper's planning model.
    pub model: GaussianPointModel<2>,
    /// The goal's distance field, if the geodesic desirability is on and there is a goal.
    pub field: Option<Arc<GoalDistance>>,
}

impl NavPlanning {
    /// The planning model of a decision in `world` under `settings`.
    pub fn new(world: &World, settings: &NavSettings) -> Self {
        let position = world.position();
        let model = crate::episode::planning_model(settings, position);
        let field = match (&settings.geodesic, world.goal()) {
            (Some(g), Some(goal)) => Some(Arc::new(goal_field(
                world.belief(),
                goal,
                position,
                settings.robot.radius,
                g,
            ))),
            _ => None,
        };
        Self { model, field }
    }
}

/// The goal's distance field of a decision at `position` on `belief` under `g` (robot of
/// `radius`): [`GoalDistance::until`] `g.reach` metres beyond the robot's value, on the belief
/// with [`unknown_walls`] when [`GeodesicSettings::unknown_wall`] is above 0 and that field still
/// has a way from the robot (the walls taken on into the unknown are a guess: when they close
/// every way, the field is the plain one).
pub fn goal_field(
    belief: &OccupancyGrid,
    goal: [f64; 2],
    position: [f64; 2],
    radius: f64,
    g: &GeodesicSettings,
) -> GoalDistance {
    let options = appraise_gridworld::GeodesicOptions {
        radius,
        margin: g.margin,
        coarsen: g.coarsen,
        band_cost: g.band_cost,
    };
    let until = Some((position, g.reach));
    if g.unknown_wall > 0.0 {
        let extended = unknown_walls(belief, g.unknown_wall);
        let f = GoalDistance::until(&extended, goal, options, until);
        if f.descent(position).is_some() {
            return f;
        }
    }
    GoalDistance::until(belief, goal, options, until)
}

/// `belief` with every unknown cell within `reach` metres of a known occupied cell made
/// occupied ([`GeodesicSettings::unknown_wall`](GeodesicSettings::unknown_wall)); the
/// distance is the chamfer distance of [`wall_distance`] (the map's outside counts as occupied).
pub fn unknown_walls(belief: &OccupancyGrid, reach: f64) -> OccupancyGrid {
    let near = wall_distance(belief, reach + belief.spec.cell_size());
    let mut out = belief.clone();
    for (v, &d) in out.cells.iter_mut().zip(&near) {
        if d <= reach && CellClass::of(*v) == CellClass::Unknown {
            *v = OCCUPIED;
        }
    }
    out
}

/// `d(z)`: the bilinear interpolation of `field` at `z`.
pub fn interpolated_distance<S: Scalar>(field: &GoalDistance, z: &SVector<S, 2>) -> S {
    let o = field.spec.origin;
    let r = field.spec.resolution;
    let u = (z[0] - S::from(o[0])) * S::from(r) - S::from(0.5);
    let v = (z[1] - S::from(o[1])) * S::from(r) - S::from(0.5);
    let (x0, y0) = (u.value().floor(), v.value().floor());
    let (fx, fy) = (u - S::from(x0), v - S::from(y0));
    let (ix, iy) = (x0 as i64, y0 as i64);
    let v00 = S::from(field.cell_value(ix, iy));
    let v10 = S::from(field.cell_value(ix + 1, iy));
    let v01 = S::from(field.cell_value(ix, iy + 1));
    let v11 = S::from(field.cell_value(ix + 1, iy + 1));
    let one = S::from(1.0);
    (one - fy) * ((one - fx) * v00 + fx * v10) + fy * ((one - fx) * v01 + fx * v11)
}

impl PlanningModel<2, 2> for NavPlanning {
    fn current_state(&self) -> IsoGaussian<2> {
        self.model.current_state()
    }

    fn remembered_state(&self, state: &SVector<f64, 2>) -> IsoGaussian<2> {
        self.model.remembered_state(state)
    }

    fn goal_coordinates<S: Scalar>(&self, z: &SVector<S, 2>) -> SVector<S, 2> {
        self.model.goal_coordinates(z)
    }

    fn goal_distance<S: Scalar>(&self, z: &SVector<S, 2>) -> Option<S> {
        self.field.as_ref().map(|f| interpolated_distance(f, z))
    }

    fn user_appraisal<S: Scalar>(
        &self,
        name: &str,
        z: &SVector<S, 2>,
        target: Option<&appraise_idiom::Target<2>>,
    ) -> Option<S> {
        self.model.user_appraisal(name, z, target)
    }

    fn motor_prior_log_prob<S: Scalar>(&self, z_a: &SVector<S, 2>) -> S {
        self.model.motor_prior_log_prob(z_a)
    }

    #[inline]
    fn transform<S: Scalar>(&self, z_a: &SVector<S, 2>) -> SVector<S, 2> {
        self.model.transform(z_a)
    }

    #[inline]
    fn transition<S: Scalar>(
        &self,
        previous: &SVector<S, 2>,
        z_a: &SVector<S, 2>,
        eps: &SVector<f64, 2>,
    ) -> SVector<S, 2> {
        self.model.transition(previous, z_a, eps)
    }

    #[inline]
    fn transition_log_prob<S: Scalar>(
        &self,
        z: &SVector<S, 2>,
        previous: &SVector<S, 2>,
        z_a: &SVector<S, 2>,
    ) -> S {
        self.model.transition_log_prob(z, previous, z_a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use appraise_gridworld::{FREE, GeodesicOptions, GridSpec, OCCUPIED, OccupancyGrid};
    use appraise_idiom::{Grad, GradExt, Target};

    fn walled() -> OccupancyGrid {
        let spec = GridSpec {
            width: 250,
            height: 150,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let mut g = OccupancyGrid::filled(spec, FREE);
        for iy in 0..112 {
            g.set(125, iy, OCCUPIED);
        }
        g
    }

    #[test]
    fn interpolated_distance_matches_the_field_and_its_gradient_the_finite_difference() {
        let opts = GeodesicOptions {
            coarsen: 4,
            band_cost: 5.0,
            ..GeodesicOptions::planner(0.35)
        };
        let f = GoalDistance::new(&walled(), [8.0, 1.0], opts);
        for p in [[2.0, 1.0], [3.33, 2.71], [6.5, 4.9]] {
            let z = SVector::<Grad<2>, 2>::new(Grad::variable(p[0], 0), Grad::variable(p[1], 1));
            let d = interpolated_distance(&f, &z);
            assert!((d.value() - f.distance(p)).abs() < 1e-12);
            let g = d.gradient();
            let h = 1e-5;
            for (i, gi) in g.iter().enumerate() {
                let mut a = p;
                let mut b = p;
                a[i] -= h;
                b[i] += h;
                let fd = (f.distance(b) - f.distance(a)) / (2.0 * h);
                assert!((gi - fd).abs() < 1e-4, "{p:?} {i}: {gi} vs {fd}");
            }
        }
        // Behind the wall the way is longer than the line.
        assert!(f.distance([2.0, 1.0]) > 6.0 + 3.0);
    }

    #[test]
    fn without_the_option_there_is_no_goal_distance_and_with_it_the_desirability_reads_the_way() {
        let mut settings = NavSettings::paper_goal_seeking();
        let world = World::new(
            walled(),
            settings.world_config(),
            [2.0, 1.0],
            Some([8.0, 1.0]),
            1,
        )
        .unwrap();
        let z = SVector::<f64, 2>::new(2.5, 1.0);
        assert!(
            NavPlanning::new(&world, &settings)
                .goal_distance(&z)
                .is_none()
        );
        settings.geodesic = Some(crate::GeodesicSettings {
            margin: 0.05,
            coarsen: 4,
            band_cost: 5.0,
            reach: 4.0,
            unknown_wall: 0.0,
        });
        settings.validate().unwrap();
        let planning = NavPlanning::new(&world, &settings);
        let d0 = planning
            .goal_distance(&SVector::<f64, 2>::new(2.0, 1.0))
            .unwrap();
        // The first scan has seen the wall 3 m ahead: the way goes round it (over its end at
        // y = 4.5 m: at least 2 hypot(3, 3.85) ~ 9.8 m, less where the field's wall is not yet
        // seen), longer than the 6 m line.
        assert!(d0 > 8.0, "{d0}");
        let goal = IsoGaussian::new(SVector::<f64, 2>::new(8.0, 1.0), 0.5 / 3.0);
        let t = Target::on_goal_distance(goal, d0);
        let towards = appraise_idiom::distance_desirability(
            &settings.appraisal,
            planning
                .goal_distance(&SVector::<f64, 2>::new(3.0, 1.0))
                .unwrap(),
            &t,
        );
        let away = appraise_idiom::distance_desirability(
            &settings.appraisal,
            planning
                .goal_distance(&SVector::<f64, 2>::new(1.0, 1.0))
                .unwrap(),
            &t,
        );
        assert!(towards > 0.0 && away == 0.0);
        settings.geodesic.as_mut().unwrap().coarsen = 0;
        assert_eq!(settings.validate().unwrap_err().field, "geodesic.coarsen");
    }

    /// `unknown_wall`: a wall seen in two stretches with an unseen 1.2 m slit between them.
    /// Without the option the field goes through the slit; with 0.6 m the slit counts as wall
    /// and the way goes round the wall's end; when the guessed walls close every way the field
    /// is the plain one.
    #[test]
    fn unknown_wall_closes_an_unseen_slit_between_seen_walls_unless_that_closes_every_way() {
        let spec = GridSpec {
            width: 250,
            height: 250,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let belief = |wall_to_edges: bool| {
            let mut g = OccupancyGrid::filled(spec, appraise_gridworld::UNKNOWN);
            let (lo, hi) = if wall_to_edges { (0, 250) } else { (50, 200) };
            for iy in (lo..110).chain(140..hi) {
                g.set(125, iy, OCCUPIED);
            }
            g
        };
        let mut g = GeodesicSettings {
            margin: 0.05,
            coarsen: 1,
            band_cost: 5.0,
            reach: 20.0,
            unknown_wall: 0.0,
        };
        let (start, goal) = ([2.0, 5.0], [8.0, 5.0]);
        let plain = goal_field(&belief(false), goal, start, 0.35, &g).distance(start);
        assert!(plain < 6.5, "{plain}");
        g.unknown_wall = 0.6;
        let extended = unknown_walls(&belief(false), 0.6);
        assert!(extended.is_occupied(125, 125) && !extended.is_occupied(100, 125));
        let round = goal_field(&belief(false), goal, start, 0.35, &g).distance(start);
        // Round the wall's end at y = 8 m (2 hypot(3, 3) ~ 8.5 m and more).
        assert!(round > 8.4, "{round}");
        let closed = goal_field(&belief(true), goal, start, 0.35, &g).distance(start);
        g.unknown_wall = 0.0;
        let open = goal_field(&belief(true), goal, start, 0.35, &g).distance(start);
        assert_eq!(closed, open);
        assert!(open < 6.5, "{open}");
        g.unknown_wall = 2.5;
        let mut settings = NavSettings::paper_goal_seeking();
        settings.geodesic = Some(g);
        assert_eq!(
            settings.validate().unwrap_err().field,
            "geodesic.unknown_wall"
        );
    }
}
