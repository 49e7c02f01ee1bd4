//! A TopoNav agent's mind as Rerun entities: its topological map, its
//! decisions ([`toponav_core::AgentTrace`]), a baseline's occupancy grid
//! and route, each reward term's increments, its LiDAR scan. Only the
//! agent's side: the simulator's world and ground truth are logged by
//! `toponav run` (crate `toponav-cli`, feature `rerun`), the live inputs
//! by `toponav-ros2 node --rerun`.
//!
//! Frames: everything the agent knows is logged under one entity for its
//! odom frame ([`AgentLogger::frame`]), in metres, z up; the robot's
//! entity ([`AgentLogger::robot`]) carries its pose.
#![warn(missing_docs)]

mod agent_logger;
pub mod geom;
pub mod map_view;

pub use agent_logger::AgentLogger;
pub mod rerun;

/// Why logging failed.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The recording stream refused (closed, I/O).
    #[error("Rerun recording: {0}")]
    Rerun(#[from] re_sdk::RecordingStreamError),
    /// The agent's `topomap.json` text did not parse.
    #[error("the agent's topomap.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Results of this crate.
pub type Result<T> = std::result::Result<T, LogError>;

/// Opens a recording written to `path` (`.rrd`).
pub fn save(application: &'static str, path: &std::path::Path) -> Result<re_sdk::RecordingStream> {
    Ok(re_sdk::RecordingStreamBuilder::new(application).save(path)?)
}

/// Opens a recording streamed to the viewer at `addr` (`HOST:PORT`), or
/// `None` when nobody listens there (checked with a 1 s TCP connect: the
/// SDK would otherwise retry silently in the background).
pub fn connect(
    application: &'static str,
    addr: std::net::SocketAddr,
) -> Result<Option<re_sdk::RecordingStream>> {
    let timeout = std::time::Duration::from_secs(1);
    if std::net::TcpStream::connect_timeout(&addr, timeout).is_err() {
        return Ok(None);
    }
    let rec = re_sdk::RecordingStreamBuilder::new(application)
        .connect_grpc_opts(format!("rerun+http://{addr}/proxy"))?;
    Ok(Some(rec))
}
