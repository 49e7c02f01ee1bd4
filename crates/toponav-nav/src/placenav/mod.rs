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
//! - **Descriptors.** PlaceNav recognises places with a CosPlace-style
//!   network on camera images. Ours is a place-recognition CNN too, but
//!   small (`toponav_learn::place::PlaceNet`: three strided 3x3
//!   convolutions on the frame area-averaged to 64 x 32, mean pool, a
//!   linear map to 32 values, unit norm; 25 k parameters), trained offline
//!   with a triplet loss rather than CosPlace's classification loss, on
//!   camera frames of teach tours of *training* worlds (`toponav
//!   train-place`, `assets/place/`). Its code replaces the detector's
//!   landmark features in the appearance distance, beside the LiDAR range
//!   ring key, which PlaceNav does not have; a forward camera sees a place
//!   passed the other way differently, the ring key does not.
//!   `placenav-features` (and `[experience] place_descriptor =
//!   "features"`) is the same agent with the ring key and detector features
//!   alone, the descriptor before 2026-12-21.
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
//!   --example place_recall -- 1000100 4`: a second teach tour of the same
//!   world gives 1 089 queries against the first tour's places, a match
//!   within 2 m is correct, the queries look any way): 53.9 % for the ring
//!   key with the learned code (open 45.2, features 54.7, terrain 62.7 %),
//!   50.0 % for the ring key with the detector's features
//!   (`placenav-features`), 51.8 % for the ring key alone, 44.0 % for the
//!   learned code alone, 23.8 % for the detector features alone; the
//!   global localiser's scan registration places 94.9 % within 2 m
//!   (`assets/place/README.md` has the table).
//! - **With and without the learned code** (`toponav eval --methods
//!   placenav,placenav-features --episodes 50 --seed 1000000`, and with
//!   `--arm no-ground-truth`): reference arm 100 / 98 / 74 % (SPL 0.83 /
//!   0.77 / 0.56) against 100 / 98 / 72 % (0.85 / 0.78 / 0.53);
//!   no-ground-truth arm 100 / 96 / 54 % (0.86 / 0.71 / 0.39) against
//!   100 / 100 / 56 % (0.89 / 0.77 / 0.42): no difference beyond the noise
//!   of 50 episodes. The filter is held to the route's window and weighted
//!   by odometry, so appearance only arbitrates among four places 1 m
//!   apart, where neither descriptor is sharp; without ground truth the
//!   start is found by scan registration, not by appearance. The learned
//!   code stays the default as PlaceNav's mechanism. On evaluation seeds
//!   (run once, after the choice) it is 5 points behind in terrain
//!   (74 against 79 %, McNemar 8 / 13 discordant, p = 0.38).

mod agent;
mod filter;

pub use agent::{PlaceNavAgent, PLACENAV_AGENT_NAME};
pub use filter::PlaceFilter;
