//! A planned path as waypoints, and its writers: CSV, GeoJSON and (in `picture`) PNG.
//!
//! [`Path::from_plan`] turns the states of a [`Plan`] into one waypoint per state: the cell centre, the
//! speed of the layer, the heading of the move into the cell (the first waypoint takes the heading of
//! the first move; a speed change keeps the heading it had), the compliance `P(v, h, c)` the cost was
//! computed from, and the cumulative cost and travel time. A speed change shows as two waypoints at the
//! same place with different speeds. The CSV has one row per waypoint with the header
//! `x,y,v,heading,p,cost,time`; the GeoJSON is one Feature with a LineString of the waypoints and, as
//! properties, the per-waypoint arrays `speeds`, `headings`, `compliance`, `cost` and the totals. Both
//! are written atomically (`output::write_atomically`).

use crate::astar::Plan;
use crate::error::PlanError;
use crate::graph::{heading_of_class, PlanGraph, MOVES};
use crate::output::write_atomically;
use coco_eval::landscape_output::Frame;
use serde_json::json;

/// One point of a path.
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoint {
    pub x: f64,
    pub y: f64,
    /// Commanded speed, m/s.
    pub speed: f64,
    /// Heading of travel in radians, counter-clockwise from east.
    pub heading: f64,
    /// Compliance of the waypoint's cell at its speed and heading.
    pub compliance: f64,
    /// Cost of the path up to and including this waypoint.
    pub cumulative_cost: f64,
    /// Seconds from the start to this waypoint at the commanded speeds.
    pub time: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub waypoints: Vec<Waypoint>,
    pub cost: f64,
}

impl Path {
    /// The waypoints of `plan` on `graph`.
    pub fn from_plan(graph: &PlanGraph, plan: &Plan) -> Path {
        let mut headings: Vec<Option<usize>> = Vec::with_capacity(plan.states.len());
        headings.push(None);
        for pair in plan.states.windows(2) {
            let (_, from_cell) = graph.split(pair[0]);
            let (_, to_cell) = graph.split(pair[1]);
            headings.push(move_heading(graph, from_cell, to_cell));
        }
        // Fill the start (and speed changes) with the nearest real move: forwards first, then backwards.
        let first_move = headings.iter().flatten().next().copied().unwrap_or(0);
        let mut current = first_move;
        for heading in headings.iter_mut() {
            match heading {
                Some(class) => current = *class,
                None => *heading = Some(current),
            }
        }
        let mut waypoints = Vec::with_capacity(plan.states.len());
        let mut cumulative_cost = 0.0;
        let mut time = 0.0;
        for (idx, (&state, heading)) in plan.states.iter().zip(&headings).enumerate() {
            let (speed_idx, cell) = graph.split(state);
            let heading = heading.unwrap_or(0);
            let speed = graph.speeds.get(speed_idx).copied().unwrap_or(0.0);
            if idx > 0 {
                let (_, previous_cell) = graph.split(plan.states[idx - 1]);
                if previous_cell == cell {
                    cumulative_cost += graph.speed_change_cost();
                    time += graph.config.speed_change_time;
                } else {
                    cumulative_cost += graph.move_cost(speed_idx, heading, cell);
                    time += graph.move_length(heading) / speed;
                }
            }
            let [x, y] = graph.grid.centre(cell);
            waypoints.push(Waypoint {
                x,
                y,
                speed,
                heading: heading_of_class(heading),
                compliance: graph.landscapes.probability(speed_idx, heading, cell),
                cumulative_cost,
                time,
            });
        }
        Path {
            waypoints,
            cost: plan.cost,
        }
    }

    /// Travel time at the commanded speeds, seconds.
    pub fn duration(&self) -> f64 {
        self.waypoints.last().map_or(0.0, |waypoint| waypoint.time)
    }

    /// Length in metres.
    pub fn length(&self) -> f64 {
        self.waypoints
            .windows(2)
            .map(|pair| (pair[1].x - pair[0].x).hypot(pair[1].y - pair[0].y))
            .sum()
    }

    /// The lowest waypoint compliance.
    pub fn min_compliance(&self) -> f64 {
        self.waypoints
            .iter()
            .map(|waypoint| waypoint.compliance)
            .fold(1.0, f64::min)
    }

    /// The CSV text: header `x,y,v,heading,p,cost,time`, fixed precision.
    pub fn to_csv(&self) -> String {
        self.to_csv_in(&Frame::LocalMetric)
    }

    /// The CSV text in the map's frame: for a lon/lat map two more columns `lon,lat` (degrees, the
    /// inverse of the map's projection; x and y stay the planner's metres).
    pub fn to_csv_in(&self, frame: &Frame) -> String {
        let lon_lat = matches!(frame, Frame::LonLat(_));
        let mut text = String::from("x,y,v,heading,p,cost,time");
        text.push_str(if lon_lat { ",lon,lat\n" } else { "\n" });
        for waypoint in &self.waypoints {
            text.push_str(&format!(
                "{:.6},{:.6},{:.3},{:.6},{:.6},{:.6},{:.6}",
                waypoint.x,
                waypoint.y,
                waypoint.speed,
                waypoint.heading,
                waypoint.compliance,
                waypoint.cumulative_cost,
                waypoint.time
            ));
            if let Frame::LonLat(projection) = frame {
                let [lon, lat] = projection.inverse([waypoint.x, waypoint.y]);
                text.push_str(&format!(",{lon:.9},{lat:.9}"));
            }
            text.push('\n');
        }
        text
    }

    /// The GeoJSON text: a FeatureCollection of one LineString feature with per-waypoint properties.
    pub fn to_geojson(&self) -> String {
        self.to_geojson_in(&Frame::LocalMetric)
    }

    /// The GeoJSON text in the map's frame: for a lon/lat map the coordinates are longitude and
    /// latitude (WGS84, as GeoJSON requires), else the planner's metres.
    pub fn to_geojson_in(&self, frame: &Frame) -> String {
        let geometry =
            geojson::Geometry::new_line_string(self.waypoints.iter().map(|waypoint| match frame {
                Frame::LonLat(projection) => projection.inverse([waypoint.x, waypoint.y]),
                Frame::LocalMetric => [waypoint.x, waypoint.y],
            }));
        let column =
            |get: fn(&Waypoint) -> f64| -> Vec<f64> { self.waypoints.iter().map(get).collect() };
        let properties = json!({
            "speeds": column(|waypoint| waypoint.speed),
            "headings": column(|waypoint| waypoint.heading),
            "compliance": column(|waypoint| waypoint.compliance),
            "cost": column(|waypoint| waypoint.cumulative_cost),
            "time": column(|waypoint| waypoint.time),
            "total_cost": self.cost,
            "duration": self.duration(),
            "length": self.length(),
        });
        let feature = geojson::Feature {
            bbox: None,
            geometry: Some(geometry),
            id: None,
            properties: properties.as_object().cloned(),
            foreign_members: None,
        };
        let collection = geojson::FeatureCollection {
            bbox: None,
            features: vec![feature],
            foreign_members: None,
        };
        format!("{}\n", geojson::GeoJson::from(collection))
    }

    pub fn write_csv(&self, path: &std::path::Path) -> Result<(), PlanError> {
        self.write_csv_in(path, &Frame::LocalMetric)
    }

    pub fn write_csv_in(&self, path: &std::path::Path, frame: &Frame) -> Result<(), PlanError> {
        write_atomically(path, self.to_csv_in(frame).as_bytes())
    }

    pub fn write_geojson(&self, path: &std::path::Path) -> Result<(), PlanError> {
        self.write_geojson_in(path, &Frame::LocalMetric)
    }

    pub fn write_geojson_in(&self, path: &std::path::Path, frame: &Frame) -> Result<(), PlanError> {
        write_atomically(path, self.to_geojson_in(frame).as_bytes())
    }
}

/// The heading class of the move between two neighbouring cells; `None` for the same cell.
fn move_heading(graph: &PlanGraph, from_cell: usize, to_cell: usize) -> Option<usize> {
    let (fx, fy) = graph.grid.column_row(from_cell);
    let (tx, ty) = graph.grid.column_row(to_cell);
    let delta = (tx as i64 - fx as i64, ty as i64 - fy as i64);
    MOVES.iter().position(|&step| step == delta)
}
