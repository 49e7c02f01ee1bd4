//! Learning for TopoNav.
//!
//! - [`nn`]: the neural-network kernels the detector and the h-DQN are
//!   built from, written for this project on a GEMM crate (measured faster
//!   than candle's CPU convolutions here; see ARCHITECTURE.md): convolution
//!   by im2col, max pooling, CBAM attention, residual blocks, linear layers,
//!   Adam; each layer has an explicit forward and backward pass.
//! - [`detector`]: the paper's landmark detector (Sec. III-B): a ResNet
//!   backbone refined by CBAM, sliding-window ROIs on the feature map, ROI
//!   pooling to `f_ROI`, a binary classifier giving `P_ROI`, NMS.
#![warn(missing_docs)]

pub mod detector;
pub mod distance;
pub mod error;
pub mod hdqn;
pub mod nn;
pub mod place;
pub mod rl;

pub use error::LearnError;
