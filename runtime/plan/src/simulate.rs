//! Flying a planned path in simulation with tracking errors replayed from recorded flights, and
//! counting crashes.
//!
//! The set point moves along the path at the planned speeds (the waypoints' times, linear in between).
//! The drone follows it with the tracking dynamics of the segment's speed (`tracking.rs`,
//! `SpeedErrors::dynamics`): the second-order controller fitted on the recorded flights where the logs
//! have positions, else first-order tracking with `tau = mean lag / speed` (about 0.45 s at every speed
//! on the testbed). On a straight segment either gives the recorded mean lag; at a bend the drone cuts
//! the corner on the inside, the faster the deeper; at the start it accelerates from rest at the start
//! point. On top of these dynamics every `time_step` seconds the next recorded deviation is applied in
//! the frame of the path's direction at the set point: the fitted model's residuals on the recorded
//! rows, or (first-order) the recorded error minus the speed's mean lag, `[along - mean, cross]`. Each
//! speed has its own replay cursor: a flight starts at a seeded random sequence and row of that speed's
//! recordings and walks on through the following rows and sequences (cyclically), so a flight replays
//! a real contiguous error history. When the set point reaches the goal
//! the drone settles for five settling times, and the flight ends.
//!
//! A crash is the drone's footprint, a disc of `radius` metres, touching a polygon of an obstacle tag
//! (the yellow obstacles: the disc's centre inside the polygon, or its distance to the polygon's
//! boundary, a parry2d polyline, at most the radius), or its centre entering a polygon of a no-fly tag
//! (the red blocks lie flat on the floor: flying over one is the violation). Between two simulated positions the
//! footprint is tested every `radius / 2` metres so a fast step cannot jump over a thin wall.

use crate::error::PlanError;
use crate::flight_log::{ErrorLibrary, SpeedErrors};
use crate::path::Path;
use crate::tracking::{DroneState, TrackingDynamics};
use coco_eval::map::{Map, Part};
use parry2d_f64::math::Vector;
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::Polyline;
use parry2d_f64::utils::point_in_poly2d;
use rand::RngExt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// One obstacle polygon: its tag, boundary and rings.
struct Obstacle {
    tag: String,
    /// True: the footprint must not touch it; false: the centre must not enter it.
    footprint: bool,
    boundary: Polyline,
    outer: Vec<Vector>,
    holes: Vec<Vec<Vector>>,
}

/// The polygons a footprint must not touch.
pub struct Obstacles {
    obstacles: Vec<Obstacle>,
}

impl Obstacles {
    /// The polygon parts of the map's features whose tag is one of `footprint_tags` (the disc must not
    /// touch them: obstacles with height) or `centre_tags` (the centre must not enter them: no-fly zones).
    pub fn from_map(map: &Map, footprint_tags: &[String], centre_tags: &[String]) -> Obstacles {
        let mut obstacles = Vec::new();
        let wanted = |tag: &String| footprint_tags.contains(tag) || centre_tags.contains(tag);
        for feature in map.features.iter().filter(|f| wanted(&f.tag)) {
            for part in &feature.parts {
                let Part::Polygon(rings) = part else { continue };
                let to_vectors = |ring: &Vec<[f64; 2]>| -> Vec<Vector> {
                    ring.iter().map(|p| Vector::new(p[0], p[1])).collect()
                };
                let mut vertices = Vec::new();
                let mut indices = Vec::new();
                for ring in rings {
                    let start = vertices.len() as u32;
                    let n = ring.len() as u32;
                    vertices.extend(to_vectors(ring));
                    for k in 0..n {
                        indices.push([start + k, start + (k + 1) % n]);
                    }
                }
                let Some(outer) = rings.first().map(to_vectors) else {
                    continue;
                };
                obstacles.push(Obstacle {
                    tag: feature.tag.clone(),
                    footprint: footprint_tags.contains(&feature.tag),
                    boundary: Polyline::new(vertices, Some(indices)),
                    outer,
                    holes: rings.iter().skip(1).map(to_vectors).collect(),
                });
            }
        }
        Obstacles { obstacles }
    }

    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// The tag of the first obstacle a disc at `centre` touches.
    pub fn hit(&self, centre: [f64; 2], radius: f64) -> Option<&str> {
        let point = Vector::new(centre[0], centre[1]);
        self.obstacles
            .iter()
            .find(|obstacle| {
                let inside = point_in_poly2d(point, &obstacle.outer)
                    && !obstacle
                        .holes
                        .iter()
                        .any(|hole| point_in_poly2d(point, hole));
                inside
                    || (obstacle.footprint
                        && obstacle.boundary.distance_to_local_point(point, false) <= radius)
            })
            .map(|obstacle| obstacle.tag.as_str())
    }
}

/// How the simulation flies.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationConfig {
    pub radius: f64,
    pub time_step: f64,
}

/// What happened on one flight.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightOutcome {
    /// The tag hit, the time and the footprint centre of the first contact.
    pub crash: Option<(String, f64, [f64; 2])>,
    /// The drone's simulated positions.
    pub track: Vec<[f64; 2]>,
}

/// A path as arc length against time, for the set point and the drone.
struct ArcPath<'a> {
    path: &'a Path,
    lengths: Vec<f64>,
}

impl<'a> ArcPath<'a> {
    fn new(path: &'a Path) -> ArcPath<'a> {
        let mut lengths = Vec::with_capacity(path.waypoints.len());
        let mut total = 0.0;
        for (idx, waypoint) in path.waypoints.iter().enumerate() {
            if idx > 0 {
                let previous = &path.waypoints[idx - 1];
                total += (waypoint.x - previous.x).hypot(waypoint.y - previous.y);
            }
            lengths.push(total);
        }
        ArcPath { path, lengths }
    }

    fn total(&self) -> f64 {
        self.lengths.last().copied().unwrap_or(0.0)
    }

    /// The set point's arc length and speed at `time`.
    fn at_time(&self, time: f64) -> (f64, f64) {
        let waypoints = &self.path.waypoints;
        for idx in 1..waypoints.len() {
            let (t0, t1) = (waypoints[idx - 1].time, waypoints[idx].time);
            if time <= t1 {
                let fraction = if t1 > t0 {
                    ((time - t0) / (t1 - t0)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let s =
                    self.lengths[idx - 1] + fraction * (self.lengths[idx] - self.lengths[idx - 1]);
                return (s, waypoints[idx].speed);
            }
        }
        (self.total(), waypoints.last().map_or(0.0, |w| w.speed))
    }

    /// The point at arc length `s` and the unit normal to the left of travel there.
    fn point(&self, s: f64) -> ([f64; 2], [f64; 2]) {
        let waypoints = &self.path.waypoints;
        let s = s.clamp(0.0, self.total());
        let mut last_normal = [0.0, 1.0];
        for idx in 1..waypoints.len() {
            let (s0, s1) = (self.lengths[idx - 1], self.lengths[idx]);
            if s1 <= s0 {
                continue;
            }
            let (a, b) = (&waypoints[idx - 1], &waypoints[idx]);
            let length = s1 - s0;
            let (ux, uy) = ((b.x - a.x) / length, (b.y - a.y) / length);
            last_normal = [-uy, ux];
            if s <= s1 {
                let fraction = (s - s0) / length;
                return (
                    [a.x + fraction * (b.x - a.x), a.y + fraction * (b.y - a.y)],
                    last_normal,
                );
            }
        }
        let end = waypoints.last().map_or([0.0, 0.0], |w| [w.x, w.y]);
        (end, last_normal)
    }
}

/// A replay cursor over one speed's recorded errors, giving each error minus the speed's mean lag.
struct Cursor<'a> {
    errors: &'a SpeedErrors,
    sequence: usize,
    row: usize,
    /// The mean along-track error of the speed: the lag the tracking dynamics produce themselves.
    mean_along: f64,
    dynamics: Option<TrackingDynamics>,
}

impl Cursor<'_> {
    /// The next recorded `[along - mean_along, cross]`, walking on through the sequences cyclically.
    fn next_residual(&mut self) -> [f64; 2] {
        for _ in 0..=self.errors.sequences.len() {
            if let Some(sequence) = self.errors.sequences.get(self.sequence) {
                // The fitted model's residuals where the library has them, else the recorded error
                // around the mean lag.
                let residual = match &sequence.residuals {
                    Some(rows) => rows.get(self.row).copied(),
                    None => sequence
                        .errors
                        .get(self.row)
                        .map(|error| [error[0] - self.mean_along, error[1]]),
                };
                if let Some(residual) = residual {
                    self.row += 1;
                    return residual;
                }
            }
            self.sequence = (self.sequence + 1) % self.errors.sequences.len().max(1);
            self.row = 0;
        }
        [0.0, 0.0]
    }
}

/// Sub-steps of the tracking dynamics per simulation step (the set point moves during a step).
const TRACKING_SUBSTEPS: usize = 10;
/// After the set point reaches the goal the drone flies on for this many time constants.
const SETTLING_TIME_CONSTANTS: f64 = 5.0;

/// One step of the tracking dynamics, from `time - time_step` to `time`: the drone follows the moving
/// set point (velocity along the path at the commanded speed, zero once it stands at the goal) with the
/// dynamics of the speed it is commanded at (kept once the set point stands at the goal, and where
/// `dynamics_of` knows none for a speed).
fn relax(
    arc: &ArcPath,
    mut state: DroneState,
    time: f64,
    time_step: f64,
    dynamics: &mut Option<TrackingDynamics>,
    dynamics_of: &dyn Fn(f64) -> Option<TrackingDynamics>,
) -> DroneState {
    let duration = arc.path.duration();
    let h = time_step / TRACKING_SUBSTEPS as f64;
    for sub in 1..=TRACKING_SUBSTEPS {
        let sub_time = time - time_step + sub as f64 * h;
        let (s, speed) = arc.at_time(sub_time.min(duration));
        if let Some(value) = dynamics_of(speed) {
            *dynamics = Some(value);
        }
        let (set_point, normal) = arc.point(s);
        let set_velocity = if sub_time < duration {
            [normal[1] * speed, -normal[0] * speed]
        } else {
            [0.0, 0.0]
        };
        state = match dynamics {
            Some(dynamics) => dynamics.step(state, set_point, set_velocity, h),
            None => DroneState {
                position: set_point,
                velocity: set_velocity,
            },
        };
    }
    state
}

/// The longest settling time of the dynamics of `speeds`.
fn longest_settling(speeds: &[f64], dynamics_of: &dyn Fn(f64) -> Option<TrackingDynamics>) -> f64 {
    speeds
        .iter()
        .filter_map(|&speed| dynamics_of(speed))
        .map(|dynamics| dynamics.settling_time())
        .fold(0.0, f64::max)
}

/// One position of a nominal track: where the tracking dynamics alone put the drone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackSample {
    pub time: f64,
    pub position: [f64; 2],
    /// The commanded speed at that time.
    pub speed: f64,
}

/// The drone's track along `path` under the tracking dynamics without recorded errors (the mean
/// behaviour: the lag and the corners it cuts), sampled every `time_step` seconds until it settled.
pub fn nominal_track(
    path: &Path,
    dynamics_of: &dyn Fn(f64) -> Option<TrackingDynamics>,
    time_step: f64,
) -> Vec<TrackSample> {
    let arc = ArcPath::new(path);
    let duration = path.duration();
    let speeds: Vec<f64> = path
        .waypoints
        .iter()
        .map(|waypoint| waypoint.speed)
        .collect();
    let end_time = duration + SETTLING_TIME_CONSTANTS * longest_settling(&speeds, dynamics_of);
    let (start, _) = arc.point(0.0);
    let mut tracked = DroneState {
        position: start,
        velocity: [0.0, 0.0],
    };
    let mut dynamics = None;
    let mut samples = Vec::new();
    let mut step = 0usize;
    loop {
        let time = step as f64 * time_step;
        if step > 0 {
            tracked = relax(&arc, tracked, time, time_step, &mut dynamics, dynamics_of);
        }
        let (_, speed) = arc.at_time(time.min(duration));
        samples.push(TrackSample {
            time,
            position: tracked.position,
            speed,
        });
        if time >= end_time || time_step.is_nan() || time_step <= 0.0 {
            return samples;
        }
        step += 1;
    }
}

/// Flies `path` once, with the replay cursors drawn from `rng`.
pub fn fly(
    path: &Path,
    library: &ErrorLibrary,
    obstacles: &Obstacles,
    config: &SimulationConfig,
    rng: &mut ChaCha8Rng,
) -> Result<FlightOutcome, PlanError> {
    let arc = ArcPath::new(path);
    let mut speeds: Vec<f64> = path.waypoints.iter().map(|w| w.speed).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let mut cursors = Vec::new();
    for speed in &speeds {
        let errors = library
            .at_speed(*speed)
            .filter(|e| e.n_errors() > 0)
            .ok_or_else(|| {
                PlanError::Input(format!(
                    "the flight logs have no cruising errors at {speed} m/s"
                ))
            })?;
        let sequence = rng.random_range(0..errors.sequences.len());
        let row = rng.random_range(0..errors.sequences[sequence].errors.len().max(1));
        cursors.push((
            *speed,
            Cursor {
                errors,
                sequence,
                row,
                mean_along: errors.mean_along().unwrap_or(0.0),
                dynamics: errors.dynamics(),
            },
        ));
    }
    let cursor_of = |cursors: &[(f64, Cursor)], speed: f64| {
        cursors
            .iter()
            .position(|(candidate, _)| (candidate - speed).abs() < 1e-9)
    };
    let dynamics_of =
        |speed: f64| cursor_of(&cursors, speed).and_then(|idx| cursors[idx].1.dynamics);
    let duration = path.duration();
    let end_time = duration + SETTLING_TIME_CONSTANTS * longest_settling(&speeds, &dynamics_of);
    let (start, _) = arc.point(0.0);
    let mut tracked = DroneState {
        position: start,
        velocity: [0.0, 0.0],
    };
    let mut dynamics = None;
    let mut track: Vec<[f64; 2]> = Vec::new();
    let mut step = 0usize;
    loop {
        let time = step as f64 * config.time_step;
        if step > 0 {
            let dynamics_of =
                |speed: f64| cursor_of(&cursors, speed).and_then(|idx| cursors[idx].1.dynamics);
            tracked = relax(
                &arc,
                tracked,
                time,
                config.time_step,
                &mut dynamics,
                &dynamics_of,
            );
        }
        let (s, speed) = arc.at_time(time.min(duration));
        // The recorded deviation around the mean lag, in the frame of the path's direction; zero once
        // the set point stands at the goal (the logs are cruising rows).
        let residual = match cursor_of(&cursors, speed) {
            Some(idx) if time < duration => cursors[idx].1.next_residual(),
            _ => [0.0, 0.0],
        };
        let (_, normal) = arc.point(s);
        let (ux, uy) = (normal[1], -normal[0]);
        let position = [
            tracked.position[0] - residual[0] * ux + residual[1] * uy,
            tracked.position[1] - residual[0] * uy - residual[1] * ux,
        ];
        let from = track.last().copied().unwrap_or(position);
        let distance = (position[0] - from[0]).hypot(position[1] - from[1]);
        let n_checks = ((distance / (config.radius * 0.5)).ceil() as usize).clamp(1, 10_000);
        for check in 1..=n_checks {
            let fraction = check as f64 / n_checks as f64;
            let centre = [
                from[0] + fraction * (position[0] - from[0]),
                from[1] + fraction * (position[1] - from[1]),
            ];
            if let Some(tag) = obstacles.hit(centre, config.radius) {
                track.push(centre);
                return Ok(FlightOutcome {
                    crash: Some((tag.to_string(), time, centre)),
                    track,
                });
            }
        }
        track.push(position);
        if time >= end_time {
            return Ok(FlightOutcome { crash: None, track });
        }
        step += 1;
    }
}

/// Flies `path` `n_flights` times from one seed (each flight draws its own replay start).
pub fn fly_many(
    path: &Path,
    library: &ErrorLibrary,
    obstacles: &Obstacles,
    config: &SimulationConfig,
    n_flights: usize,
    seed: u64,
) -> Result<Vec<FlightOutcome>, PlanError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n_flights)
        .map(|_| fly(path, library, obstacles, config, &mut rng))
        .collect()
}
