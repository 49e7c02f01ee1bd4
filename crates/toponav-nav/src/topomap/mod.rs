//! The `topomap` baseline: topological navigation over convex free-space
//! clusters joined by portals, after F. Bloechliger, M. Fehr, M. Dymczyk,
//! T. Schneider and R. Siegwart, "Topomap: Topological Mapping and
//! Navigation Based on Visual SLAM Maps" (ICRA 2018), driving with our DWA.
//!
//! Per control step ([`TopomapAgent`]):
//! 1. the LiDAR scan (and a new elevation patch) updates the `frontier`
//!    baseline's log-odds [`OccupancyGrid`](crate::frontier::OccupancyGrid)
//!    in the odom frame;
//! 2. the passable cells ([`FreeSpace`]: not occupied, farther than the
//!    robot radius from every occupied cell; unknown cells count as
//!    passable) are segmented into convex clusters, and touching clusters
//!    are joined by portals, their shared boundary ([`ClusterMap`]);
//! 3. A* over the cluster graph ([`RoutePlanner`]) runs from the robot's
//!    cluster to the goal's; the route's waypoints are one point on each
//!    portal, slid along its comfortable part to shorten the route
//!    ([`pull_waypoints`]);
//! 4. the DWA drives towards the farthest point of the densified route
//!    within `lookahead_m` that is in line of sight (the `frontier`
//!    baseline's [`PathFollower`](crate::frontier::PathFollower), inside
//!    [`RouteFollower`]; [`Driver`]);
//! 5. the space is re-segmented and the route re-planned when enough cells
//!    changed between passable and not (checked every `check_period_s`),
//!    when an obstacle appears on the route ahead, when the robot strays
//!    from the route, and when it is stuck ([`Watchdog`]: the remaining
//!    route did not shrink for `progress_timeout_s`; the next portal then
//!    costs `stuck_portal_penalty_m` more, so A* tries another way).
//!
//! # Faithful to Bloechliger et al. (2018)
//! - The map is a graph of convex free-space clusters, with portals (the
//!   shared free boundary between two clusters) as edges; convexity is what
//!   makes it navigable: the straight segment between two points of one
//!   cluster stays in free space, so a route through portal points is
//!   collision-free in the (inflated) map.
//! - Clusters cover the free space completely and do not overlap.
//! - Planning is A* over the cluster graph with portal points as
//!   waypoints, and a local planner (our DWA) follows them.
//!
//! # Adapted or simplified, and why
//! - **A prior map only in the `same-prior` arm.** The paper builds Topomap
//!   offline from a visual-SLAM voxel map; our scenarios are unknown
//!   environments, so in the default arm the grid is built online from the
//!   LiDAR and the map is rebuilt as it changes. In the evaluation's
//!   `same-prior` arm the agent is given the teach tour the experience
//!   baselines get ([`toponav_core::Agent::set_experience`]) and
//!   integrates its scans into the grid at reset, placed by the episode's
//!   initial pose: a 2D LiDAR map of the tour rather than a visual-SLAM
//!   voxel map, and without the tour's elevation. Unknown cells are passable (optimistic, as the `frontier`
//!   baseline's goal-directed estimate), so a route to the goal exists
//!   through unexplored space; it is corrected as the walls are seen.
//! - **2D grid, rectangles.** The paper clusters free voxels of a 3D map
//!   (convex clusters grown from seeds and merged while convex), in the
//!   horizontal plane for a ground robot. We grow axis-aligned rectangles
//!   of passable cells greedily: a square seeded at the first unclaimed
//!   cell (row by row) grown diagonally, then widened and heightened, each
//!   side capped at `max_cluster_side_m`. Rectangles are convex by
//!   construction, portals between them are axis-aligned segments found by
//!   walking each rectangle's right and top edge, and the whole
//!   segmentation is linear in the number of cells, so it can run whenever
//!   the grid changes in a 10 Hz loop on one core (on the 40 m built-in
//!   worlds, about 50k-100k cells and 500-2000 clusters, `act` took
//!   0.15-0.4 ms median and under 5 ms at the 99th percentile, re-plans
//!   included); merging clusters while they stay convex (the
//!   paper's step) would cost a convexity test per merge and gain little
//!   on a grid. The cap keeps portal midpoints, whose distances are the
//!   A* edge costs, close to the straight route.
//! - **Inflation instead of a robot-sized free-space test:** clusters hold
//!   only cells whose centre is farther than the robot radius (plus
//!   `inflation_margin_m`) from every occupied cell, the `frontier`
//!   planner's chamfer clearance; a cell's free extent beyond its centre is
//!   left to the DWA, which checks the real scan.
//! - **Comfortable portal points** (ours): a portal's waypoint may only lie
//!   on the part of it whose cells have `comfort_clearance_m` of clearance
//!   (or at its point of greatest clearance when none has), so routes pass
//!   through the middle of gaps and keep off corners: tight, corner-hugging
//!   routes made the DWA overshoot narrow gaps at speed.
//! - **A* over portals.** The search nodes are the portals (their
//!   midpoints) rather than the clusters: edge cost = distance between the
//!   midpoints of two portals of one cluster, heuristic = straight distance
//!   to the goal. The route's waypoints are then slid along their portals
//!   to where the polyline is shortest (a few relaxation passes; each point
//!   stays on its portal, so every segment stays inside its cluster).
//! - **Re-planning policy** (ours; the paper plans once on a static map):
//!   see step 5 above. After a re-segmentation for a changed grid the old
//!   route is kept while it is clear, unless the new one is shorter by
//!   `switch_hysteresis_m` (against flip-flopping).
//! - **No localization:** the grid is built on the odometry pose as given
//!   (as every method in this harness sees it), so it drifts with odometry.
//! - When the goal's cluster is not connected to the robot's (or either
//!   lies outside every cluster by more than 1 m), the agent falls back to
//!   the `dwa` method (the DWA straight at the goal) and retries every
//!   `check_period_s`. A waypoint far behind is faced by turning in place
//!   (below 0.2 m/s), as in the `frontier` baseline; a waypoint that needs
//!   a tighter arc than the robot can turn at its speed makes it brake
//!   while turning (without this the DWA circled close waypoints).
//! - The stuck test is twofold ([`Watchdog`]): no shrinking of the remaining
//!   route, or no leaving a `stuck_box_m` radius, within
//!   `progress_timeout_s` (re-plans reset the first test's reference).
//! - The robot stops when odometry puts it within `goal_stop_fraction`
//!   (half) of the goal radius, not at its edge: odometry drifts, and the
//!   episode ends on the true position.

mod agent;
mod clusters;
mod config;
mod driver;
mod follow;
mod route;
mod space;
mod watchdog;

pub use agent::{TopomapAgent, TOPOMAP_AGENT_NAME};
pub use clusters::{Cluster, ClusterMap, Portal};
pub use config::TopomapConfig;
pub use driver::Driver;
pub use follow::RouteFollower;
pub use route::{pull_waypoints, Route, RoutePlanner};
pub use space::FreeSpace;
pub use watchdog::Watchdog;
