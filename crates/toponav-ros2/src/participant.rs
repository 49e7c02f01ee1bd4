//! The DDS participant (one per process) and the ROS 2 node on it.
//!
//! With `dds.loopback_only` (the default) RustDDS may use only the loopback
//! interface: `with_only_networks([127.0.0.1])` leaves no interface that can
//! multicast (Linux's `lo` has no MULTICAST flag), so no multicast socket
//! is created and nothing is sent to a multicast group; discovery goes by
//! unicast to the well-known SPDP ports on 127.0.0.1
//! (`same_host_loopback(true)`), and only 127.0.0.1 locators are advertised.
//! The receive sockets still bind the wildcard address (RustDDS does not
//! offer otherwise); nothing is sent anywhere but 127.0.0.1.

use crate::error::bad;
use crate::params::RosParams;
use anyhow::{Context as _, Result};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::{Context, Node, NodeName, NodeOptions};
use std::net::{IpAddr, Ipv4Addr};

/// Which interfaces the participant uses.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Interfaces {
    /// 127.0.0.1 only, no multicast.
    LoopbackOnly,
    /// These local IPv4 addresses.
    Only(Vec<Ipv4Addr>),
    /// Every interface (RustDDS's default).
    All,
}

impl Interfaces {
    /// From the `[dds]` parameters (validated).
    pub fn from_params(p: &RosParams) -> Result<Self> {
        if p.dds.loopback_only {
            return Ok(Self::LoopbackOnly);
        }
        if p.dds.interfaces.is_empty() {
            return Ok(Self::All);
        }
        let addrs = p
            .dds
            .interfaces
            .iter()
            .map(|a| {
                a.parse::<Ipv4Addr>()
                    .map_err(|_| bad(format!("dds.interfaces: `{a}` is not an IPv4 address")))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self::Only(addrs))
    }

    /// A short description for the start-up line.
    pub fn describe(&self) -> String {
        match self {
            Self::LoopbackOnly => "loopback only (127.0.0.1, unicast, no multicast)".into(),
            Self::Only(a) => format!(
                "interfaces {}",
                a.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Self::All => "all interfaces".into(),
        }
    }
}

/// Creates the ROS 2 context on domain `domain_id` with `interfaces`.
pub fn context(domain_id: u16, interfaces: &Interfaces) -> Result<Context> {
    let b = DomainParticipantBuilder::new(domain_id);
    let b = match interfaces {
        Interfaces::LoopbackOnly => b
            .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
            .same_host_loopback(true),
        Interfaces::Only(a) => b.with_only_networks(a.iter().map(|x| IpAddr::V4(*x))),
        Interfaces::All => b,
    };
    let dp = b.build().map_err(|e| {
        anyhow::anyhow!("creating the DDS participant on domain {domain_id}: {e:?}")
    })?;
    Context::from_domain_participant(dp)
        .map_err(|e| anyhow::anyhow!("creating the ROS 2 context: {e:?}"))
}

/// Creates the node `/name` (no rosout, no parameter services: the node
/// is configured by its parameter file and flags).
pub fn node(ctx: &Context, name: &str) -> Result<Node> {
    let n = NodeName::new("/", name).map_err(|e| anyhow::anyhow!("node name `{name}`: {e:?}"))?;
    ctx.new_node(
        n,
        NodeOptions::new()
            .enable_rosout(false)
            .start_parameter_services(false),
    )
    .map_err(|e| anyhow::anyhow!("creating node `{name}`: {e:?}"))
    .context("starting ROS 2")
}
