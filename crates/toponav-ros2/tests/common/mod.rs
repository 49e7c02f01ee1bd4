//! Helpers of the DDS integration tests: child processes of the built
//! binary (stopped on drop), their JSON status lines, and a `/cmd_vel`
//! probe. Every test uses its own ROS domain id; all traffic is loopback.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};
use toponav_ros2::endpoints::{drain, subscription};
use toponav_ros2::msgs::geometry_msgs::Twist;
use toponav_ros2::participant::{self, Interfaces};
use toponav_ros2::qos;

/// The binary under test.
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_toponav-ros2")
}

/// A scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-ros2-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// A running `toponav-ros2` process; SIGTERM then SIGKILL on drop.
pub struct Proc {
    pub child: Child,
    pub lines: Receiver<String>,
    pub stderr: PathBuf,
}

impl Proc {
    /// Starts `toponav-ros2 ARGS`, stdout read line by line, stderr to `log`.
    pub fn spawn(args: &[&str], log: PathBuf) -> Self {
        let err = std::fs::File::create(&log).expect("log file");
        let mut child = Command::new(bin())
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::from(err))
            .spawn()
            .expect("spawns toponav-ros2");
        let out = child.stdout.take().expect("piped stdout");
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(out).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Self {
            child,
            lines: rx,
            stderr: log,
        }
    }

    /// Sends SIGTERM (a graceful stop).
    pub fn term(&self) {
        let _ = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status();
    }

    /// Waits for the exit, at most `limit`.
    pub fn wait(&mut self, limit: Duration) -> Option<ExitStatus> {
        let t = Instant::now();
        while t.elapsed() < limit {
            if let Ok(Some(s)) = self.child.try_wait() {
                return Some(s);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }

    /// The first JSON line with `"event": event` within `limit`.
    pub fn wait_event(&self, event: &str, limit: Duration) -> Option<serde_json::Value> {
        let t = Instant::now();
        while let Some(left) = limit.checked_sub(t.elapsed()) {
            let Ok(line) = self.lines.recv_timeout(left) else {
                return None;
            };
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&line) {
                if v["event"] == event {
                    return Some(v);
                }
            }
        }
        None
    }

    /// What the process wrote to stderr so far.
    pub fn log(&self) -> String {
        std::fs::read_to_string(&self.stderr).unwrap_or_default()
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.term();
            if self.wait(Duration::from_secs(3)).is_none() {
                let _ = self.child.kill();
                let _ = self.child.wait();
            }
        }
    }
}

/// A `/cmd_vel` subscriber in the test process (loopback only).
pub struct CmdVelProbe {
    sub: ros2_client::Subscription<Twist>,
    _node: ros2_client::Node,
    _ctx: ros2_client::Context,
}

impl CmdVelProbe {
    /// Subscribes on `domain`.
    pub fn new(domain: u16) -> Self {
        let ctx = participant::context(domain, &Interfaces::LoopbackOnly).expect("context");
        let mut node = participant::node(&ctx, "test_probe").expect("node");
        let sub = subscription(&mut node, "cmd_vel", "/cmd_vel", qos::sensor_in()).expect("sub");
        Self {
            sub,
            _node: node,
            _ctx: ctx,
        }
    }

    /// Commands `(arrival, v, w)` received during `d`.
    pub fn collect(&self, d: Duration) -> Vec<(Instant, f64, f64)> {
        let mut out = Vec::new();
        let t = Instant::now();
        while t.elapsed() < d {
            drain(&self.sub, |r| {
                if let Ok(m) = r {
                    out.push((Instant::now(), m.linear.x, m.angular.z));
                }
            });
            std::thread::sleep(Duration::from_millis(5));
        }
        out
    }

    /// Waits (at most `limit`) for a command with `|v| + |w| > 0`.
    pub fn wait_nonzero(&self, limit: Duration) -> bool {
        let t = Instant::now();
        while t.elapsed() < limit {
            if self
                .collect(Duration::from_millis(100))
                .iter()
                .any(|c| c.1.abs() + c.2.abs() > 1e-9)
            {
                return true;
            }
        }
        false
    }
}

/// Whether this process (or any) joined the DDS multicast group
/// 239.255.0.1 on some interface (`/proc/net/igmp`, little-endian hex).
pub fn joined_dds_multicast() -> bool {
    std::fs::read_to_string("/proc/net/igmp")
        .map(|s| s.contains("0100FFEF"))
        .unwrap_or(false)
}
