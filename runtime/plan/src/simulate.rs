//! Flying a planned path in simulation with tracking errors replayed from recorded flights, and
//! counting crashes.
//!
//! The set point moves along the path at the planned speeds (the waypoints' times, linear in between).
//! Every `time_step` seconds the next recorded `[along, cross]` error of the current segment's speed is
//! applied in the frame of the set point's recent motion: the recordings show the error lying along the
//! set point's velocity (the drone trails by `along`, about 0.09 m at 0.2 m/s and 0.45 m at 1 m/s, with
//! a cross-track part of a few centimetres), so the drone is placed `along` metres behind the set point
//! on the chord to where the set point was `along / v` seconds earlier, and `cross` metres to the right
//! of that chord (error = target - estimate). On a straight segment this is the path itself, delayed; on
//! a bend the chord cuts the corner, and the faster the flight the longer the lag and the deeper the cut,
//! which is how the real flights hit obstacles. Each speed has its own replay cursor: a flight starts at
//! a seeded random sequence and row of that speed's recordings and walks on through the following rows
//! and sequences (cyclically), so a flight replays a real contiguous error history. The flight ends when
//! the set point reaches the goal.
//!
//! A crash is the drone's footprint, a disc of `radius` metres, touching a polygon of an obstacle tag
//! (the yellow obstacles: the disc's centre inside the polygon, or its distance to the polygon's
//! boundary, a parry2d polyline, at most the radius), or its centre entering a polygon of a no-fly tag
//! (the red blocks lie flat on the floor: flying over one is the violation). Between two simulated positions the
//! footprint is tested every `radius / 2` metres so a fast step cannot jump over a thin wall.

use crate::error::PlanError;
use crate::flight_log::{ErrorLibrary, SpeedErrors};
use crate::path::Path;
use coco_eval::map::{Map, Part};
use parry2d_f64::math::Vector;
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::Polyline;
use parry2d_f64::utils::point_in_poly2d;
use rand::Rng;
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

/// A replay cursor over one speed's recorded errors.
struct Cursor<'a> {
    errors: &'a SpeedErrors,
    sequence: usize,
    row: usize,
}

impl Cursor<'_> {
    fn next(&mut self) -> [f64; 2] {
        for _ in 0..=self.errors.sequences.len() {
            if let Some(sequence) = self.errors.sequences.get(self.sequence) {
                if let Some(error) = sequence.errors.get(self.row) {
                    self.row += 1;
                    return *error;
                }
            }
            self.sequence = (self.sequence + 1) % self.errors.sequences.len().max(1);
            self.row = 0;
        }
        [0.0, 0.0]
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
        let sequence = rng.gen_range(0..errors.sequences.len());
        let row = rng.gen_range(0..errors.sequences[sequence].errors.len().max(1));
        cursors.push((
            *speed,
            Cursor {
                errors,
                sequence,
                row,
            },
        ));
    }
    let duration = path.duration();
    let mut track: Vec<[f64; 2]> = Vec::new();
    let mut step = 0usize;
    loop {
        let time = step as f64 * config.time_step;
        let (s, speed) = arc.at_time(time.min(duration));
        let error = cursors
            .iter_mut()
            .find(|(candidate, _)| (candidate - speed).abs() < 1e-9)
            .map_or([0.0, 0.0], |(_, cursor)| cursor.next());
        let (target, tangent_normal) = arc.point(s);
        let lag_time = if speed > 0.0 {
            error[0].max(0.0) / speed
        } else {
            0.0
        };
        let (earlier, _) = arc.point(arc.at_time((time.min(duration) - lag_time).max(0.0)).0);
        let chord = [target[0] - earlier[0], target[1] - earlier[1]];
        let chord_length = chord[0].hypot(chord[1]);
        // The direction of recent motion; on the first step (no motion yet) the path's own direction.
        let (ux, uy) = if chord_length > 1e-9 {
            (chord[0] / chord_length, chord[1] / chord_length)
        } else {
            (tangent_normal[1], -tangent_normal[0])
        };
        let position = [
            target[0] - error[0] * ux + error[1] * uy,
            target[1] - error[0] * uy - error[1] * ux,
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
        if time >= duration {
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
