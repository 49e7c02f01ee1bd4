//! [`Renamed`]: an agent under another name (a built-in method's agent as
//! another row: `ving-ridge`, `ltvn-ridge`, `placenav-features`, and the
//! registrations of [`crate::renamed`]).

use toponav_core::{Agent, AgentSummary, EpisodeStart, Experience, Observation, Pose2, Twist};

/// `inner`, reporting `name` as its [`Agent::name`]; everything else is
/// `inner`'s.
pub struct Renamed {
    /// The name it reports.
    pub name: String,
    /// The agent that drives.
    pub inner: Box<dyn Agent>,
}

impl Agent for Renamed {
    fn name(&self) -> &str {
        &self.name
    }
    fn reset(&mut self, start: &EpisodeStart) {
        self.inner.reset(start)
    }
    fn act(&mut self, obs: &Observation) -> Twist {
        self.inner.act(obs)
    }
    fn set_prior_map(&mut self, topomap_json: &str) -> Result<(), toponav_core::AgentError> {
        self.inner.set_prior_map(topomap_json)
    }
    fn accepts_prior_map(&self) -> bool {
        self.inner.accepts_prior_map()
    }
    fn needs_experience(&self) -> bool {
        self.inner.needs_experience()
    }
    fn accepts_experience(&self) -> bool {
        self.inner.accepts_experience()
    }
    fn set_experience(&mut self, experience: &Experience) -> Result<(), toponav_core::AgentError> {
        self.inner.set_experience(experience)
    }
    fn set_initial_pose(&mut self, pose_in_map: Pose2) {
        self.inner.set_initial_pose(pose_in_map)
    }
    fn lifelong(&self) -> bool {
        self.inner.lifelong()
    }
    fn summary(&self) -> AgentSummary {
        self.inner.summary()
    }
    fn set_tracing(&mut self, on: bool) {
        self.inner.set_tracing(on)
    }
    fn trace(&self) -> Option<toponav_core::AgentTrace> {
        self.inner.trace()
    }
}
