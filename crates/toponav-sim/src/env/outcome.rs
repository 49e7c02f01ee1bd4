//! What a step and an episode report besides the observation.

/// What one step reports besides the observation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutcome {
    /// Sparse extrinsic reward: 1 when the goal is reached, else 0.
    pub reward: f64,
    /// The episode ended by reaching the goal (or by a collision when the
    /// config ends episodes on collision).
    pub terminated: bool,
    /// The episode ended by the time limit.
    pub truncated: bool,
    /// The robot touched an obstacle or steep terrain during this step.
    pub collided: bool,
    /// The goal was reached (ground truth).
    pub reached_goal: bool,
}

/// Ground-truth statistics of the running (or finished) episode.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeStats {
    /// Reached the goal within the time limit.
    pub success: bool,
    /// Elapsed simulated time, seconds.
    pub time_s: f64,
    /// Distance driven, metres (ground truth).
    pub path_length_m: f64,
    /// Fraction of the reachable free area seen, [0, 1].
    pub coverage: f64,
    /// Collision incidents: contact begins, not within 1 s and 0.2 m of the
    /// previous contact (pushing against one obstacle is one incident).
    pub collisions: u32,
    /// Steps spent in contact.
    pub contact_steps: u32,
    /// Shortest collision-free path, metres.
    pub shortest_path_m: f64,
    /// Time limit of the episode, seconds.
    pub time_limit_s: f64,
    /// Straight-line distance from the robot to the goal at the end, metres.
    pub final_goal_distance_m: f64,
    /// The episode hit its time limit.
    pub timed_out: bool,
    /// Control steps taken.
    pub steps: u64,
}
