//! Neural-network kernels, each with an explicit forward and backward pass
//! over one image (CHW feature maps) or a batch of rows (linear layers).
//! Parameters and gradients are flat vectors ([`ParamStore`]), so gradients
//! from several threads are summed with one loop and Adam is one loop.

pub mod adam;
pub mod block;
pub mod cbam;
pub mod conv;
pub mod gemm;
pub mod linear;
pub mod map;
pub mod params;
pub mod pool;
pub mod weights;

pub use adam::{Adam, AdamConfig};
pub use block::{BlockCache, ResBlock};
pub use cbam::{Cbam, CbamCache};
pub use conv::{Conv2d, ConvCache};
pub use linear::Linear;
pub use map::{relu, relu_backward, sigmoid, FeatureMap};
pub use params::{Init, ParamEntry, ParamRef, ParamStore};
pub use pool::MaxPool2d;
