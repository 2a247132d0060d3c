//! The robot's planning model with the geodesic goal distance of
//! [`NavSettings::geodesic`](crate::NavSettings::geodesic) (beyond the paper, issue 33).

use appraise_gridworld::{GoalDistance, World};
use appraise_idiom::{GaussianPointModel, IsoGaussian, PlanningModel, Scalar};
use nalgebra::SVector;
use std::sync::Arc;

use crate::settings::NavSettings;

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
            (Some(g), Some(goal)) => {
                let options = appraise_gridworld::GeodesicOptions {
                    radius: settings.robot.radius,
                    margin: g.margin,
                    coarsen: g.coarsen,
                    band_cost: g.band_cost,
                };
                Some(Arc::new(GoalDistance::until(
                    world.belief(),
                    goal,
                    options,
                    Some((position, g.reach)),
                )))
            }
            _ => None,
        };
        Self { model, field }
    }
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

    fn user_appraisal<S: Scalar>(&self, name: &str, z: &SVector<S, 2>) -> Option<S> {
        self.model.user_appraisal(name, z)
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
