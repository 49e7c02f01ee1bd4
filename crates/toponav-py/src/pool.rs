//! The episode threads of an environment (one for `NativeEnv`, `n` for
//! `NativeVecEnv`) and the one channel their replies share.
//!
//! Commands go to a worker without waiting; replies are taken in the order
//! the workers finish ([`Pool::recv`]), which is what the asynchronous
//! `send`/`recv` API of `TopoNavEnvPool` needs, or all at once for the
//! synchronous step ([`Pool::exchange`]). Each worker's episode depends
//! only on its own commands, so the order replies arrive in never changes
//! an episode.

use crate::spec::EnvSpec;
use crate::worker::{Command, Reply, Worker};
use std::sync::mpsc::{channel, Receiver};
use std::sync::{Arc, Mutex};

/// Where one worker stands.
#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    /// A decision is pending: the last reply asked for one.
    waiting: bool,
    /// A command was sent and its reply not yet taken.
    in_flight: bool,
}

/// `n` episode threads and their shared reply channel.
pub struct Pool {
    workers: Vec<Worker>,
    replies: Mutex<Receiver<(usize, Reply)>>,
    slots: Mutex<Vec<Slot>>,
}

impl Pool {
    /// Starts `n` threads for `spec`, each with its own copy of the
    /// method's trained agent.
    pub fn start(spec: &Arc<EnvSpec>, n: usize) -> Result<Pool, String> {
        let agent = spec.agent()?;
        let (tx, rx) = channel();
        let workers = (0..n)
            .map(|i| Worker::start(spec.clone(), agent.clone(), i, tx.clone()))
            .collect();
        Ok(Pool {
            workers,
            replies: Mutex::new(rx),
            slots: Mutex::new(vec![Slot::default(); n]),
        })
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.workers.len()
    }

    /// Always false: a pool has at least one environment.
    pub fn is_empty(&self) -> bool {
        self.workers.is_empty()
    }

    fn slots(&self) -> std::sync::MutexGuard<'_, Vec<Slot>> {
        self.slots.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Sends `cmd` to environment `i` without waiting. Errors: `i` out of
    /// range, a command of `i` still in flight, an answer with no decision
    /// pending (before the first reset, after the episode ended).
    pub fn send(&self, i: usize, cmd: Command) -> Result<(), String> {
        let mut slots = self.slots();
        let n = slots.len();
        let slot = slots
            .get_mut(i)
            .ok_or_else(|| format!("env id {i} is outside 0..{n}"))?;
        if slot.in_flight {
            return Err(format!(
                "env {i} already has a command in flight: recv() its reply first"
            ));
        }
        if matches!(cmd, Command::Act(_)) && !slot.waiting {
            return Err(format!(
                "env {i}: step() with no episode running: the episode ended (or never \
                 started); reset it"
            ));
        }
        self.workers[i].send(cmd)?;
        slot.in_flight = true;
        Ok(())
    }

    /// Seconds the threads have spent working on commands, summed (see
    /// [`Worker::busy_s`]): what a step costs on the Rust side, for the
    /// benchmark's breakdown.
    pub fn busy_s(&self) -> f64 {
        self.workers.iter().map(Worker::busy_s).sum()
    }

    /// Number of environments whose reply has not been taken.
    pub fn in_flight(&self) -> usize {
        self.slots().iter().filter(|s| s.in_flight).count()
    }

    /// Waits for the next reply of any environment in flight: `(id, reply)`.
    pub fn recv(&self) -> Result<(usize, Reply), String> {
        if self.in_flight() == 0 {
            return Err("recv() with nothing in flight: send() actions or resets first".into());
        }
        let (i, r) = {
            let rx = self.replies.lock().unwrap_or_else(|e| e.into_inner());
            crate::worker::spin_recv(&rx)
                .map_err(|_| "the environment threads have stopped".to_string())?
        };
        let mut slots = self.slots();
        slots[i].in_flight = false;
        slots[i].waiting = r.error.is_none() && !(r.terminated || r.truncated);
        Ok((i, r))
    }

    /// Sends every command, then waits for all their replies; returns them
    /// ordered by environment index. Needs nothing else in flight.
    pub fn exchange(&self, cmds: Vec<(usize, Command)>) -> Result<Vec<(usize, Reply)>, String> {
        if self.in_flight() > 0 {
            return Err(
                "a synchronous step while asynchronous sends are in flight: recv() them first"
                    .into(),
            );
        }
        let k = cmds.len();
        for (i, c) in cmds {
            self.send(i, c)?;
        }
        let mut out = (0..k).map(|_| self.recv()).collect::<Result<Vec<_>, _>>()?;
        out.sort_by_key(|(i, _)| *i);
        Ok(out)
    }
}
