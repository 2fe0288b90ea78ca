//! How the drone follows its moving set point: first-order tracking (the position relaxes towards the
//! set point with one time constant) or a second-order controller fitted to recorded flights.
//!
//! The second-order model is a PD position controller with a share of velocity feedforward:
//! `a = w^2 (s - p) + 2 z w (k s' - v)` for set point `s`, its velocity `s'`, the drone's position `p`
//! and velocity `v`, natural frequency `w`, damping `z` and feedforward share `k`. On a straight line at
//! speed `u` it trails by `2 z (1 - k) u / w`; at a bend its inertia carries it on before it turns, so it
//! cuts the corner less than a first-order lag of the same size (which turns towards the set point at
//! once). The model is fitted per commanded speed by simulating every recorded cruising stretch from its
//! recorded start (position and velocity) on its recorded set points and velocities, and minimising the
//! mean squared distance to the recorded positions: a coarse grid over (w, z, k), then three finer grids
//! around the best point. On the real testbed flights it halves the position error of the best
//! first-order fit at 1 m/s (docs/notes/planner.md).

/// Where the drone is and how it moves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DroneState {
    pub position: [f64; 2],
    pub velocity: [f64; 2],
}

/// The tracking dynamics at one commanded speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrackingDynamics {
    /// `p' = (s - p) / time_constant`.
    FirstOrder { time_constant: f64 },
    /// `p'' = w^2 (s - p) + 2 z w (k s' - p')`.
    SecondOrder {
        natural_frequency: f64,
        damping: f64,
        feedforward: f64,
    },
}

impl TrackingDynamics {
    /// The state `dt` seconds later, with the set point and its velocity held over the step.
    pub fn step(
        &self,
        state: DroneState,
        set_point: [f64; 2],
        set_velocity: [f64; 2],
        dt: f64,
    ) -> DroneState {
        match *self {
            TrackingDynamics::FirstOrder { time_constant } => {
                let keep = if time_constant > 0.0 {
                    (-dt / time_constant).exp()
                } else {
                    0.0
                };
                let position = [
                    set_point[0] + keep * (state.position[0] - set_point[0]),
                    set_point[1] + keep * (state.position[1] - set_point[1]),
                ];
                let velocity = if dt > 0.0 {
                    [
                        (position[0] - state.position[0]) / dt,
                        (position[1] - state.position[1]) / dt,
                    ]
                } else {
                    state.velocity
                };
                DroneState { position, velocity }
            }
            TrackingDynamics::SecondOrder {
                natural_frequency: w,
                damping: z,
                feedforward: k,
            } => {
                // Semi-implicit Euler: the velocity first, then the position with the new velocity.
                let mut velocity = state.velocity;
                let mut position = state.position;
                for axis in 0..2 {
                    let acceleration = w * w * (set_point[axis] - position[axis])
                        + 2.0 * z * w * (k * set_velocity[axis] - velocity[axis]);
                    velocity[axis] += acceleration * dt;
                    position[axis] += velocity[axis] * dt;
                }
                DroneState { position, velocity }
            }
        }
    }

    /// The model in a few words, e.g. `second-order w 2.06 z 0.91 k 0.48` or `first-order tau 0.47 s`.
    pub fn describe(&self) -> String {
        match *self {
            TrackingDynamics::FirstOrder { time_constant } => {
                format!("first-order tau {time_constant:.2} s")
            }
            TrackingDynamics::SecondOrder {
                natural_frequency,
                damping,
                feedforward,
            } => format!("second-order w {natural_frequency:.2} z {damping:.2} k {feedforward:.2}"),
        }
    }

    /// How far the drone trails its set point on a straight line at `speed` once settled.
    pub fn steady_lag(&self, speed: f64) -> f64 {
        match *self {
            TrackingDynamics::FirstOrder { time_constant } => time_constant * speed,
            TrackingDynamics::SecondOrder {
                natural_frequency,
                damping,
                feedforward,
            } => {
                if natural_frequency > 0.0 {
                    2.0 * damping * (1.0 - feedforward) * speed / natural_frequency
                } else {
                    0.0
                }
            }
        }
    }

    /// The time the drone needs to settle onto a new course, seconds: the time constant, or the
    /// second-order envelope's `1 / (z w)`.
    pub fn settling_time(&self) -> f64 {
        match *self {
            TrackingDynamics::FirstOrder { time_constant } => time_constant,
            TrackingDynamics::SecondOrder {
                natural_frequency,
                damping,
                ..
            } => {
                let rate = damping * natural_frequency;
                if rate > 0.0 {
                    1.0 / rate
                } else {
                    0.0
                }
            }
        }
    }
}

/// One recorded cruising stretch in the world frame, rows `time_step` apart.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedStretch {
    pub time_step: f64,
    pub set_points: Vec<[f64; 2]>,
    pub set_velocities: Vec<[f64; 2]>,
    pub positions: Vec<[f64; 2]>,
    pub velocities: Vec<[f64; 2]>,
}

/// Sub-steps per recorded row when a model is simulated on a stretch.
const FIT_SUBSTEPS: usize = 4;

/// The mean squared distance between `dynamics` simulated on the stretches and the recorded
/// positions, and the number of rows compared.
fn squared_error(dynamics: &TrackingDynamics, stretches: &[RecordedStretch]) -> (f64, usize) {
    let mut sum = 0.0;
    let mut rows = 0;
    for stretch in stretches {
        let (Some(&position), Some(&velocity)) =
            (stretch.positions.first(), stretch.velocities.first())
        else {
            continue;
        };
        let mut state = DroneState { position, velocity };
        let dt = stretch.time_step / FIT_SUBSTEPS as f64;
        for row in 1..stretch.positions.len() {
            let set_point = stretch.set_points[row - 1];
            let set_velocity = stretch.set_velocities[row - 1];
            for _ in 0..FIT_SUBSTEPS {
                state = dynamics.step(state, set_point, set_velocity, dt);
            }
            let recorded = stretch.positions[row];
            let error = (state.position[0] - recorded[0]).powi(2)
                + (state.position[1] - recorded[1]).powi(2);
            if !error.is_finite() {
                return (f64::INFINITY, rows.max(1));
            }
            sum += error;
            rows += 1;
        }
    }
    (sum, rows)
}

/// What `dynamics` leaves unexplained on `stretch`: per row `[along, cross]` of the simulated minus the
/// recorded position, in the frame of the set point's heading (along its velocity, cross to the left),
/// the sign convention of the logs' `error` (target minus estimate). The simulation replays these on top
/// of the same dynamics; None for a stretch without rows.
pub fn residuals(dynamics: &TrackingDynamics, stretch: &RecordedStretch) -> Option<Vec<[f64; 2]>> {
    let position = *stretch.positions.first()?;
    let velocity = *stretch.velocities.first()?;
    let mut state = DroneState { position, velocity };
    let dt = stretch.time_step / FIT_SUBSTEPS as f64;
    let mut rows = Vec::with_capacity(stretch.positions.len());
    for row in 0..stretch.positions.len() {
        if row > 0 {
            for _ in 0..FIT_SUBSTEPS {
                state = dynamics.step(
                    state,
                    stretch.set_points[row - 1],
                    stretch.set_velocities[row - 1],
                    dt,
                );
            }
        }
        let recorded = stretch.positions[row];
        let offset = [
            state.position[0] - recorded[0],
            state.position[1] - recorded[1],
        ];
        let [vx, vy] = stretch.set_velocities[row];
        let speed = vx.hypot(vy);
        let (ux, uy) = if speed > 0.0 {
            (vx / speed, vy / speed)
        } else {
            (1.0, 0.0)
        };
        rows.push([
            offset[0] * ux + offset[1] * uy,
            -offset[0] * uy + offset[1] * ux,
        ]);
    }
    Some(rows)
}

/// The root mean squared position error of `dynamics` on the stretches (metres; None without rows).
pub fn rms_error(dynamics: &TrackingDynamics, stretches: &[RecordedStretch]) -> Option<f64> {
    let (sum, rows) = squared_error(dynamics, stretches);
    (rows > 0).then(|| (sum / rows as f64).sqrt())
}

/// The second-order model that fits the stretches best (None without usable rows).
pub fn fit_second_order(stretches: &[RecordedStretch]) -> Option<TrackingDynamics> {
    let usable: Vec<RecordedStretch> = stretches
        .iter()
        .filter(|stretch| {
            stretch.time_step > 0.0
                && stretch.time_step.is_finite()
                && stretch.positions.len() >= 2
                && stretch.set_points.len() == stretch.positions.len()
                && stretch.set_velocities.len() == stretch.positions.len()
                && stretch.velocities.len() == stretch.positions.len()
        })
        .cloned()
        .collect();
    // The fastest natural frequency simulated stably at the recorded rate with FIT_SUBSTEPS.
    let finest_step = usable
        .iter()
        .map(|stretch| stretch.time_step / FIT_SUBSTEPS as f64)
        .fold(f64::INFINITY, f64::min);
    if !finest_step.is_finite() {
        return None;
    }
    let max_frequency = (0.5 / finest_step).min(12.0);
    let model = |w: f64, z: f64, k: f64| TrackingDynamics::SecondOrder {
        natural_frequency: w,
        damping: z,
        feedforward: k,
    };
    let score = |w: f64, z: f64, k: f64| {
        let (sum, rows) = squared_error(&model(w, z, k), &usable);
        if rows == 0 {
            f64::INFINITY
        } else {
            sum / rows as f64
        }
    };
    // (centre, half-width, points per axis) for w, z, k.
    let mut centre = [0.5 * (1.0 + max_frequency), 0.9, 0.5];
    let mut half_width = [0.5 * (max_frequency - 1.0), 0.6, 0.5];
    let mut best = (f64::INFINITY, centre);
    for points in [8usize, 5, 5, 5] {
        for iw in 0..points {
            for iz in 0..points {
                for ik in 0..points {
                    let at = |i: usize, axis: usize| {
                        let fraction = i as f64 / (points - 1) as f64;
                        centre[axis] - half_width[axis] + 2.0 * half_width[axis] * fraction
                    };
                    let w = at(iw, 0).clamp(0.5, max_frequency);
                    let z = at(iz, 1).clamp(0.05, 3.0);
                    let k = at(ik, 2).clamp(0.0, 1.0);
                    let value = score(w, z, k);
                    if value < best.0 {
                        best = (value, [w, z, k]);
                    }
                }
            }
        }
        centre = best.1;
        for (width, points_span) in half_width.iter_mut().zip([points; 3]) {
            *width *= 2.0 / (points_span - 1) as f64;
        }
    }
    best.0
        .is_finite()
        .then(|| model(best.1[0], best.1[1], best.1[2]))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A stretch flown by `truth` on an L-shaped set-point path at `speed`.
    fn flown(truth: &TrackingDynamics, speed: f64) -> RecordedStretch {
        let time_step = 0.05;
        let mut stretch = RecordedStretch {
            time_step,
            set_points: Vec::new(),
            set_velocities: Vec::new(),
            positions: Vec::new(),
            velocities: Vec::new(),
        };
        let mut state = DroneState {
            position: [-truth.steady_lag(speed), 0.0],
            velocity: [speed, 0.0],
        };
        for row in 0..120 {
            let time = row as f64 * time_step;
            let (set_point, set_velocity) = if time < 3.0 {
                ([speed * time, 0.0], [speed, 0.0])
            } else {
                ([speed * 3.0, speed * (time - 3.0)], [0.0, speed])
            };
            stretch.set_points.push(set_point);
            stretch.set_velocities.push(set_velocity);
            stretch.positions.push(state.position);
            stretch.velocities.push(state.velocity);
            for _ in 0..FIT_SUBSTEPS {
                state = truth.step(state, set_point, set_velocity, time_step / 4.0);
            }
        }
        stretch
    }

    #[test]
    fn the_fit_recovers_a_second_order_controller_from_its_own_flights() {
        let truth = TrackingDynamics::SecondOrder {
            natural_frequency: 3.0,
            damping: 0.7,
            feedforward: 0.2,
        };
        let stretches = vec![flown(&truth, 1.0), flown(&truth, 0.8)];
        let fitted = fit_second_order(&stretches).unwrap();
        let rms = rms_error(&fitted, &stretches).unwrap();
        assert!(rms < 0.01, "{fitted:?}: rms {rms}");
        assert!((fitted.steady_lag(1.0) - truth.steady_lag(1.0)).abs() < 0.03);
    }

    #[test]
    fn first_order_tracking_trails_by_its_time_constant_times_the_speed() {
        let dynamics = TrackingDynamics::FirstOrder { time_constant: 0.5 };
        let mut state = DroneState::default();
        for step in 1..=2000 {
            let time = step as f64 * 0.005;
            state = dynamics.step(state, [time, 0.0], [1.0, 0.0], 0.005);
        }
        let lag = 10.0 - state.position[0];
        assert!((lag - dynamics.steady_lag(1.0)).abs() < 0.01, "{lag}");
        let second = TrackingDynamics::SecondOrder {
            natural_frequency: 2.0,
            damping: 0.9,
            feedforward: 0.5,
        };
        assert!((second.steady_lag(1.0) - 0.45).abs() < 1e-12);
    }
}
