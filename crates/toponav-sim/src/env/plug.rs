//! A plugged-in camera detector (the [`Detector`] seam): when set, the env
//! renders the camera at the detector's rate and asks the detector for the
//! frame's detections instead of reading the oracle.

use super::{every, Env};
use crate::error::SimError;
use crate::sensors::{Camera, CameraConfig};
use crate::world::World;
use rand_chacha::ChaCha8Rng;
use toponav_core::{CameraIntrinsics, Detections, Detector, Header, Image, Observation, Pose2};

/// Xor'ed into the episode seed for the camera's noise stream, so rendering
/// frames never draws from (and never shifts) the LiDAR/odometry/oracle
/// stream of the same episode.
pub(super) const CAMERA_SEED_XOR: u64 = 0xC0FF_EE00_CA3E_7A11;

/// A detector with the camera that feeds it.
pub(super) struct Plugged {
    detector: Box<dyn Detector>,
    camera: Camera,
    intrinsics: CameraIntrinsics,
    /// Control steps per frame.
    every: u64,
}

impl Plugged {
    /// Whether control step `step` takes a frame (always at the first sense).
    /// Horizontal field of view of the camera, degrees.
    pub(super) fn fov_deg(&self) -> f64 {
        self.camera.config().hfov_deg
    }

    pub(super) fn due(&self, first: bool, step: u64) -> bool {
        first || step.is_multiple_of(self.every)
    }

    /// Renders the camera at the true `pose` (world frame) with `rng` into
    /// `obs.image` and replaces `obs.detections` with the detector's, both
    /// stamped `{stamp: t, seq: step / every}`.
    pub(super) fn frame(
        &mut self,
        world: &World,
        pose: Pose2,
        t: f64,
        step: u64,
        rng: &mut ChaCha8Rng,
        obs: &mut Observation,
    ) {
        let header = Header {
            stamp: t,
            seq: step / self.every,
        };
        let image = obs.image.get_or_insert_with(Image::default);
        self.camera.render(world, pose, rng, image);
        image.header = header;
        obs.detections.header = header;
        obs.detections.items.clear();
        self.detector
            .detect(image, &self.intrinsics, &obs.scan, &mut obs.detections);
        // The header is the env's, whatever the detector wrote.
        obs.detections.header = header;
    }
}

impl Env {
    /// Plugs in a camera-based `detector`: from the next control step on
    /// which a frame is due (every `round(1 / (camera.rate_hz * dt))` steps,
    /// counted from the episode start) the env renders `camera` at the true
    /// pose into [`Observation::image`] and reports `detector`'s detections
    /// in [`Observation::detections`] instead of the oracle's. Camera noise
    /// uses its own stream derived from the episode seed, so the LiDAR and
    /// odometry readings of an episode do not change (the oracle keeps
    /// running on the side, see [`Env::oracle_detections`]). Replaces any
    /// detector set before; set it before [`Env::reset`] so that every frame
    /// of the episode comes from it.
    ///
    /// # Errors
    /// [`SimError::Config`] naming the `camera.*` field when `camera` is out
    /// of range.
    pub fn set_detector(
        &mut self,
        detector: Box<dyn Detector>,
        camera: CameraConfig,
    ) -> Result<(), SimError> {
        let cam = Camera::new(&camera, &self.world)?;
        self.plugged = Some(Plugged {
            detector,
            intrinsics: cam.intrinsics(),
            every: every(camera.rate_hz, self.cfg.robot.limits.dt),
            camera: cam,
        });
        Ok(())
    }

    /// Unplugs the detector (if any): detections come from the oracle again
    /// from its next frame on, and the observation carries no image.
    pub fn clear_detector(&mut self) {
        self.plugged = None;
        if let Some(ep) = self.ep.as_mut() {
            ep.obs.image = None;
        }
    }

    /// Name of the plugged-in detector ([`Detector::name`]), `None` when the
    /// oracle is in use.
    pub fn detector_name(&self) -> Option<&str> {
        self.plugged.as_ref().map(|p| p.detector.name())
    }

    /// The oracle's latest detections while a detector is plugged in (ground
    /// truth to compare it with; the oracle's noise settings apply), `None`
    /// without a detector (the oracle's are then in the observation).
    pub fn oracle_detections(&self) -> Option<&Detections> {
        self.plugged.as_ref()?;
        self.ep.as_ref().map(|e| &e.oracle_detections)
    }

    /// The camera feeding the plugged-in detector, if any.
    pub fn detector_camera(&self) -> Option<&Camera> {
        self.plugged.as_ref().map(|p| &p.camera)
    }
}
