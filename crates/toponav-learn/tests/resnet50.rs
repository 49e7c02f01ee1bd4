//! The paper's ResNet-50 backbone configuration builds, has ResNet-50's
//! size, and runs (on a 256x128 image: stride 32 leaves 4x8 cells).

use std::time::Instant;
use toponav_learn::detector::{Arch, DetectorConfig, DetectorModel};

#[test]
fn resnet50_configuration_builds_and_detects() {
    let cfg = DetectorConfig {
        arch: Arch::Resnet50,
        cbam: toponav_learn::detector::CbamPlacement::EveryBlock,
        input_width: 256,
        input_height: 128,
        window_widths_px: vec![16.0, 32.0, 64.0],
        window_spans_px: vec![[0.0, 80.0], [32.0, 80.0]],
        window_step_px: 16.0,
        ..Default::default()
    };
    // Without attention: ResNet-50's convolutions (23.5 M parameters; 25.6 M
    // with its ImageNet classifier, which a detector does not have) plus the
    // ROI head's fc (2048 x 4 bins -> 64: 0.52 M).
    let plain = DetectorModel::new(&cfg.without_attention())
        .unwrap()
        .store
        .len();
    assert!(
        (23_900_000..24_200_000).contains(&plain),
        "{plain} parameters"
    );
    // CBAM on all 16 blocks adds its shared MLPs, 2 C^2 / r each (r = 8).
    let m = DetectorModel::new(&cfg).unwrap();
    let p = m.store.len();
    let mlp: usize = [(256usize, 3usize), (512, 4), (1024, 6), (2048, 3)]
        .iter()
        .map(|&(c, n)| n * (2 * c * c / 8 + c / 8 + c + 2 * 49 + 1))
        .sum();
    assert_eq!(p, plain + mlp, "CBAM parameters");
    assert_eq!(m.feature_hw(), (4, 8));
    let rgb = vec![128u8; 256 * 128 * 3];
    let x = m.input(&rgb).unwrap();
    let t0 = Instant::now();
    let d = m.detect_with_threshold(&x, 0.0);
    eprintln!(
        "ResNet-50 + CBAM: {p} parameters, {:.2} G multiply-adds, forward {:.0} ms, {} boxes",
        m.forward_macs() as f64 / 1e9,
        t0.elapsed().as_secs_f64() * 1e3,
        d.len()
    );
    assert!(!d.is_empty());
    assert_eq!(d[0].feature.len(), 64);
}
