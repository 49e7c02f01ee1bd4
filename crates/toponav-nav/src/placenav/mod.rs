//! The `placenav` baseline, inspired by L. Suomela, J. Kalliola, H. Edelman and
//! J.-K. Kämäräinen, "PlaceNav: Topological Navigation through Place
//! Recognition" (ICRA 2024), driving with our DWA.
//!
//! Before its episodes the agent is given one teach traversal of the world
//! (the harness's `teach` budget, the same for every method that uses one).
//!
//! Per control step ([`PlaceNavAgent`]):
//! 1. every `decision_period_s` the current scan and detections become a
//!    [`PlaceDescriptor`](crate::experience::PlaceDescriptor) and a
//!    discrete Bayesian filter over the places of the route being followed
//!    ([`PlaceFilter`]) predicts (PlaceNav's forward window, -1..+2 places,
//!    weighted by the odometry displacement along the route) and corrects
//!    (appearance likelihood); its most probable place is where the robot
//!    is;
//! 2. the subgoal is the next place after it on the shortest route to the
//!    place nearest the goal (re-planned when localisation leaves the
//!    route, skipped ahead when it is further along);
//! 3. the DWA drives to the subgoal's pose; from the goal's place the robot
//!    drives straight at the goal.
//!
//! # Faithful to Suomela et al. (2024)
//! - The map is a topological graph of places from a prior traversal, the
//!   teach run's images (here: scans and detections) in order.
//! - Localisation is place recognition of the current observation against
//!   the places' descriptors, made temporally consistent by a discrete
//!   Bayesian filter over the route's places whose motion model is
//!   PlaceNav's window: from a place, one place back to two ahead.
//! - The next place on the route is the subgoal of the local controller.
//!
//! # Adapted or simplified, and why
//! - **Descriptors.** PlaceNav uses a place-recognition network (CosPlace
//!   style) on camera images. We have no such network for our renders; the
//!   descriptor is the LiDAR range ring key plus the mean `f_ROI` features
//!   of TopoNav's own detector (the rule for learned models of the
//!   baselines), compared by cosine / L1 distance, with no head trained.
//! - **Waypoints from poses.** PlaceNav's controller (GNM) predicts
//!   waypoints towards the subgoal image. Ours drives to the subgoal place's
//!   recorded pose, expressed in the episode's odom frame through the
//!   initial pose the harness gives (as an operator sets it on a robot);
//!   the place recognised still decides which place is the subgoal.
//! - **Goals are positions**, not goal images: the route ends at the place
//!   nearest the goal, and the robot then drives straight at the goal.
//! - **Revisit edges.** Besides consecutive places, places recorded within
//!   `revisit_m` of each other that look alike are joined (loop closures),
//!   so the teach tour is a graph and not only a route.
//! - **Odometry in the filter.** Within the window, the motion model
//!   weights each place by how well its distance along the route matches
//!   the odometry displacement along the route (`motion_sigma_m`), so
//!   odometry enters once, as relative motion. Until 2026-12-20 the filter
//!   instead spread belief symmetrically over the graph and multiplied in
//!   an absolute odometry likelihood (2 m) at every update, which counted
//!   the same odometry again and again and made localisation mostly
//!   odometry; on validation seeds (`toponav eval --methods placenav
//!   --episodes 50 --seed 1000000`) that version reached 100 / 98 / 78 %
//!   (open / features / terrain) against 100 / 96 / 68 % for this one: with
//!   belief held to the route, the filter cannot relocalise the robot off
//!   it after a detour, and re-plans only when the route watchdog gives an
//!   edge up. On the evaluation seeds (`toponav eval`, 100 per scenario)
//!   the two went the other way, 100 / 96 / 83 % before and 100 / 99 / 84 %
//!   after (SPL 0.84 / 0.76 / 0.60 and 0.86 / 0.76 / 0.63): the filter's
//!   effect on success is within the noise of these sets.
//! - **Initial place**: the place most probable under a Gaussian around
//!   the given initial pose times the appearance likelihood, instead of
//!   global place recognition alone (the same information `ving` and
//!   `ltvn` get); the route is planned from it.
//! - An edge that makes no progress for `progress_timeout_s` is avoided for
//!   the rest of the episode (PlaceNav has no repair; without it the robot
//!   would push against the same obstacle until the time limit).
//! - **Without an initial pose** (the evaluation's `no-ground-truth` arm)
//!   the route follower first localises globally on the tour
//!   ([`crate::experience::GlobalLocaliser`]: appearance ranking, then
//!   scan registration), as PlaceNav's filter would start from its belief.
//!
//! # What the descriptor is worth (measured, validation seeds)
//! - **Recall@1 on held-out places** (`cargo run --release -p toponav-eval
//!   --example place_recall -- 1000000 4`: a second teach tour of the same
//!   world gives 1 135 queries against the first tour's places, a match
//!   within 2 m is correct): 50.7 % for the descriptor (open 34.7, features
//!   55.2, terrain 62.5 %), 54.4 % for its LiDAR ring key alone, 22.1 % for
//!   the detector features alone; the global localiser's scan registration
//!   places 95.1 % of the queries within 2 m. The detector's features,
//!   trained to find landmarks rather than to tell places apart, lower the
//!   ring key's recall when mixed in: this is why appearance adds little to
//!   `placenav`, and why a learned place descriptor (PlaceNav's CosPlace
//!   network) is the component still missing.
//! - **Appearance on and off in the `no-ground-truth` arm** (`toponav eval
//!   --methods placenav --arm no-ground-truth --episodes 30 --seed 1000000`,
//!   then with `[experience] filter_temperature = 1000`, a flat appearance
//!   likelihood; motion sigma 0.25 m, before its tuning): success 100 /
//!   96.7 / 53.3 % with appearance against 100 / 96.7 / 43.3 % without (SPL
//!   0.88 / 0.76 / 0.41 against 0.88 / 0.77 / 0.33): in terrain, where the
//!   route is left most often, appearance is worth 3 of 30 episodes, within
//!   the noise of 30.

mod agent;
mod filter;

pub use agent::{PlaceNavAgent, PLACENAV_AGENT_NAME};
pub use filter::PlaceFilter;
