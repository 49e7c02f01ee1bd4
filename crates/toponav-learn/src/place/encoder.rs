//! [`PlaceNet`] as `placenav`'s place-recognition model
//! ([`toponav_nav::experience::PlaceEncoder`]).

use super::net::PlaceNet;
use toponav_core::Image;
use toponav_nav::experience::PlaceEncoder;

impl PlaceEncoder for PlaceNet {
    fn encode(&self, image: &Image) -> Vec<f32> {
        self.encode_rgb(image.width as usize, image.height as usize, &image.data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::place::PlaceNetConfig;

    #[test]
    fn the_seam_gives_the_networks_own_unit_norm_code() {
        let net = PlaceNet::new(PlaceNetConfig::default(), 3).unwrap();
        let mut im = Image::new(128, 64);
        im.data
            .iter_mut()
            .enumerate()
            .for_each(|(i, v)| *v = (i * 7 % 251) as u8);
        let code = PlaceEncoder::encode(&net, &im);
        assert_eq!(code, net.encode_rgb(128, 64, &im.data));
        assert_eq!(code.len(), net.cfg.dim);
        let n: f32 = code.iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!((n - 1.0).abs() < 1e-4, "{n}");
        assert!(PlaceEncoder::encode(&net, &Image::default()).is_empty());
    }
}
