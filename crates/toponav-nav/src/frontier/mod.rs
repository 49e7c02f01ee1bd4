//! The `frontier` reference baseline: frontier-based exploration
//! (B. Yamauchi, "A frontier-based approach for autonomous exploration",
//! CIRA 1997) adapted to goal-directed navigation in an unknown environment,
//! driving with our DWA; and `frontier-nearest`, the same agent with
//! Yamauchi's own rule ([`FrontierRule::Nearest`]): head for the nearest
//! frontier by path cost, whatever the goal, until known free space
//! reaches the goal, then A* to the goal. Both share every part below and
//! the `[frontier]` settings; `frontier-nearest` takes `w_goal` as 0.
//!
//! Per control step ([`FrontierAgent`]):
//! 1. the LiDAR scan updates an occupancy grid in the odom frame
//!    ([`OccupancyGrid`]), and a new elevation patch marks its
//!    non-traversable cells occupied;
//! 2. every `replan_period_s` (2 Hz by default), or at once when an
//!    obstacle appears on the path ahead, the target is reached or it makes
//!    no progress: if known free space (inflated by the robot radius)
//!    reaches the goal, A* plans to it ([`GridPlanner`]); otherwise a
//!    Dijkstra search from the robot gives the path cost to every frontier
//!    cell ([`FrontierFinder`]) and the robot heads for the frontier cell
//!    minimising `path_cost + w_goal * |cell - goal|` ([`choose_frontier`];
//!    `w_goal = 0` for `frontier-nearest`);
//! 3. the DWA drives towards the farthest path point within `lookahead_m`
//!    that is in line of sight ([`PathFollower`]); a target whose remaining
//!    path does not shrink for `progress_timeout_s` is given up
//!    ([`TargetTracker`]).
//!
//! # Faithful to Yamauchi (1997)
//! - An evidence grid whose cells are classified open, unknown or occupied
//!   by comparing their occupancy probability with the prior (we use a
//!   small log-odds band around it).
//! - Frontier edge cells are open cells adjacent to unknown ones; adjacent
//!   edge cells form frontier regions, and regions smaller than a minimum
//!   size (about the robot's size, `min_frontier_size_m`) are ignored.
//! - The robot goes to the nearest accessible frontier along a grid path
//!   through known open space, with reactive obstacle avoidance (our DWA)
//!   doing the driving; a frontier it cannot make progress towards within a
//!   timeout is marked inaccessible, and visited frontiers are not chosen
//!   again (both through one [`Blacklist`]).
//!
//! # Adapted or simplified, and why
//! - **Goal-directed** (our task gives the goal; Yamauchi explores until
//!   nothing is left): the goal is the target whenever known free space
//!   reaches it; otherwise frontiers are scored `path_cost + w_goal *
//!   straight_distance(frontier, goal)`. With `w_goal = 0` this is
//!   Yamauchi's nearest frontier (the `frontier-nearest` method, whatever
//!   `w_goal` says); with the default `w_goal = 1` it is the
//!   length of the shortest route to the goal through that frontier if
//!   unknown space were free (an optimistic A*-style estimate). A goal path
//!   that makes no progress within the timeout is put aside for as long.
//! - **Sensor and grid:** a 360-degree 2D LiDAR with a log-odds
//!   (Bayesian) update and a fixed inverse sensor model (free along each
//!   beam, occupied at the return, `+inf` free up to `range_max`, `NaN` and
//!   `-inf` ignored, per REP-117) replaces Yamauchi's sonar + laser evidence
//!   grid; since the LiDAR sees all around, there is no 360-degree sensor
//!   sweep on arriving at a frontier. Beams are used up to `max_range_m`
//!   (10 m), where the beam fan is still denser than the cells. The
//!   elevation patch's non-traversable cells are occupied (our addition for
//!   the 2.5D worlds). Edge cells need an unknown side neighbour (4-adjacency);
//!   regions are 8-connected. Enclosed unknown pockets up to `max_pocket_m2`
//!   (obstacle interiors whose outline the LiDAR leaves with gaps) make no
//!   frontiers ([`FrontierFinder`]): without this the robot circles boxes
//!   trying to see inside them.
//! - **Target point:** the best reachable cell of a frontier region rather
//!   than the region's centroid (which can lie inside an obstacle or in
//!   unknown space); a region's score is that of its best cell.
//! - **Planner:** A* / Dijkstra with octile moves and a Nav2-like inflation
//!   cost instead of Yamauchi's depth-first grid search: the frontier score
//!   needs true path costs, and paths that keep off walls suit the DWA.
//! - **Replanning** at a fixed rate with hysteresis (`switch_hysteresis_m`)
//!   instead of only on arrival: the goal becomes reachable while driving
//!   and frontiers recede as the robot approaches them.
//! - **No localization:** the grid is built on the odometry pose as given
//!   (as every method in this harness sees it), so it drifts with odometry.
//! - **Bounded memory:** the grid starts empty, grows in `grow_margin_m`
//!   chunks to cover what was sensed, and never exceeds `max_extent_m` per
//!   side (it then slides with the robot and forgets the far end).
//! - When nothing known reaches the goal or any frontier, the agent falls
//!   back to the `dwa` method (the DWA straight at the goal) until a replan
//!   finds a target. A waypoint far behind is faced by turning in place
//!   (below 0.2 m/s; faster, the DWA brakes and turns).
//! - The robot stops when odometry says it is within the goal radius, like
//!   every agent here (odometry drift can leave it just outside).

mod agent;
mod config;
mod geom;
mod goal_field;
mod grid;
mod path;
mod planner;
mod regions;
mod selection;
mod target;

pub use agent::{FrontierAgent, FRONTIER_AGENT_NAME, FRONTIER_NEAREST_AGENT_NAME};
pub use config::FrontierConfig;
pub(crate) use geom::{line_cells, mappable};
pub use geom::{GridGeom, MAX_COORD_M};
pub use goal_field::GoalField;
pub use grid::{CellState, GridFeed, OccupancyGrid};
pub use path::PathFollower;
pub use planner::GridPlanner;
pub use regions::{FrontierFinder, FrontierRegion};
pub use selection::{choose_frontier, Blacklist, FrontierChoice, FrontierRule, SelectionParams};
pub use target::{Target, TargetTracker};
