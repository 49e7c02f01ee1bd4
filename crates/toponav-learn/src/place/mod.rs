//! The learned global place descriptor of the `placenav` baseline.
//!
//! Visual place recognition in the spirit of NetVLAD (Arandjelovic et al.
//! 2016) and CosPlace (Berton et al. 2022), but tiny, so it runs on a CPU
//! well under a millisecond per frame: a camera frame is area-resampled to
//! a small input (64 x 32 pixels by default), passed through a few strided
//! 3x3 convolutions with ReLU, averaged over the image, mapped by a linear
//! head to `dim` values and L2-normalised. Two frames show the same place
//! when their descriptors' cosine is high.
//! - [`PlaceNet`] is the network ([`PlaceNet::encode_rgb`] on a camera
//!   frame, [`PlaceNet::encode_small`] on an image already at the input
//!   size; weights in safetensors with format [`PLACE_FORMAT`]);
//! - [`train_place`] fits it with a triplet loss on recorded tours
//!   ([`PlaceSample`]: pose, time and a small image): an anchor, a
//!   positive from the same world that is near, looks the same way and is
//!   not just the next frame of its tour, a negative from the same world
//!   far away; it keeps the epoch with the best held-out
//!   [`recall_at_1`] on tours of validation worlds;
//! - [`downsample_rgb`] shrinks frames to the input size (for storing
//!   training images small, and inside [`PlaceNet::encode_rgb`], so
//!   training and inference see the same pixels).

mod encoder;
mod mining;
pub mod net;
mod recall;
mod resample;
pub mod train;

#[cfg(test)]
mod tests;

pub use net::{PlaceNet, PlaceNetConfig, PLACE_FORMAT};
pub use resample::downsample_rgb;
pub use train::{
    recall_at_1, train_place, PlaceEpochLog, PlaceSample, PlaceTrainConfig, TrainedPlace,
    VAL_HEADING_RAD, VAL_RADIUS_M,
};
