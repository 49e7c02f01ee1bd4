//! The place-recognition seam of `placenav`: a model that turns a camera
//! frame into a global descriptor, as PlaceNav (Suomela et al. 2024)
//! recognises places with a CosPlace-style network.
//!
//! The learned implementation is `toponav_learn::place::PlaceNet`, a small
//! CNN trained offline with a triplet loss on camera frames of teach tours
//! of *training* worlds (`toponav train-place`; `assets/place/`). The agent
//! encodes every place of its graph from the keyframe's camera frame
//! ([`toponav_core::Keyframe::image`]) and its current frame at each
//! decision; the codes go into [`crate::experience::PlaceDescriptor::code`].

use toponav_core::Image;

/// A global place descriptor from a camera frame.
pub trait PlaceEncoder: std::fmt::Debug + Send + Sync {
    /// Unit-norm descriptor of `image` (RGB8, any size the model accepts);
    /// empty when the model cannot encode it (an empty or malformed frame).
    fn encode(&self, image: &Image) -> Vec<f32>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experience::PlaceDescriptor;

    /// Mean colour as a 3-vector, normalised: a stand-in model.
    #[derive(Debug)]
    struct MeanColour;

    impl PlaceEncoder for MeanColour {
        fn encode(&self, image: &Image) -> Vec<f32> {
            let mut v = [0f32; 3];
            for px in image.data.chunks_exact(3) {
                v.iter_mut().zip(px).for_each(|(a, &b)| *a += b as f32);
            }
            let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
            if n > 0.0 {
                v.iter().map(|x| x / n).collect()
            } else {
                Vec::new()
            }
        }
    }

    #[test]
    fn codes_from_an_encoder_separate_frames_the_features_cannot() {
        let frame = |rgb: [u8; 3]| {
            let mut im = Image::new(4, 2);
            im.data
                .chunks_exact_mut(3)
                .for_each(|px| px.copy_from_slice(&rgb));
            im
        };
        let base = PlaceDescriptor::default();
        let red = base
            .clone()
            .with_code(MeanColour.encode(&frame([200, 0, 0])));
        let red2 = base
            .clone()
            .with_code(MeanColour.encode(&frame([100, 0, 0])));
        let blue = base
            .clone()
            .with_code(MeanColour.encode(&frame([0, 0, 90])));
        assert!(red.distance(&red2) < 1e-6);
        assert!(red.distance(&blue) > 0.2);
        assert!(MeanColour.encode(&Image::new(2, 2)).is_empty());
    }
}
