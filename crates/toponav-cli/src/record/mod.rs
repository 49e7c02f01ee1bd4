//! Episode recorders of `toponav run`: they watch every control step
//! (`toponav_eval::runner::run_episode_logged`'s observer) and write what
//! the robot saw, knew and did into files other tools open.
//!
//! - [`bag::BagRecorder`]: a rosbag2 file in MCAP storage (`--mcap`), for
//!   `ros2 bag play`, Foxglove and RViz.
//!
//! A recorder only reads: the episode is the same with or without it.

pub mod bag;
