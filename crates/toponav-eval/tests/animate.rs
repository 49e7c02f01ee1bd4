//! The animated episode GIF (`toponav run --animate`).

use std::sync::Arc;
use toponav_eval::methods::make_agent;
use toponav_eval::runner::{episode_seed, run_episode, run_episode_observed, EpisodeId};
use toponav_eval::viz::animate::{AnimationOptions, EpisodeAnimator, GifInfo};
use toponav_eval::TopoNavConfig;
use toponav_sim::{Env, Scenario};

/// Runs one short `toponav-heuristic` episode (20 m open arena) with an
/// animator of at most `max_frames` frames; returns the GIF, its info, the
/// record's JSON and the last frame as drawn (RGBA).
fn animate(max_frames: usize) -> (Vec<u8>, GifInfo, String, Vec<u8>) {
    let mut cfg = TopoNavConfig::default();
    cfg.sim.scenario.size = 20.0;
    let seed = 11; // a training seed: the test pins behaviour, reports nothing
    let world = Arc::new(Scenario::Open.generate(seed, &cfg.sim).unwrap());
    let mut env = Env::new(world, cfg.sim.clone()).unwrap();
    let mut agent = make_agent("toponav-heuristic", &cfg, &toponav_eval::Models::new()).unwrap();
    let id = EpisodeId {
        scenario: "open".into(),
        world_seed: seed,
        pair: 0,
        episode_seed: episode_seed(seed, 0),
    };
    let mut anim = EpisodeAnimator::new(AnimationOptions {
        max_frames,
        ..AnimationOptions::default()
    });
    let rec = run_episode_observed(&mut env, agent.as_mut(), &id, &mut |e, a, _, done| {
        anim.observe(e, a, done)
    })
    .unwrap();
    let (bytes, info) = anim.encode(&env).unwrap();
    let last = anim.render_frame(&env, info.frames - 1).unwrap();
    assert!(anim.render_frame(&env, info.frames).is_none());
    let rec = serde_json::to_string(&rec).unwrap();
    (bytes, info, rec, last.data().to_vec())
}

/// Decodes `bytes`, composing frames as a viewer does (disposal: keep);
/// returns (width, height, frame count, last composed RGBA image).
fn decode(bytes: &[u8]) -> (u32, u32, usize, Vec<u8>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(bytes).expect("a GIF header");
    let (w, h) = (d.width() as usize, d.height() as usize);
    let mut canvas = vec![0u8; w * h * 4];
    let mut n = 0;
    while let Some(f) = d.read_next_frame().expect("a valid frame") {
        assert!(f.left as usize + f.width as usize <= w);
        assert!(f.top as usize + f.height as usize <= h);
        for y in 0..f.height as usize {
            for x in 0..f.width as usize {
                let s = (y * f.width as usize + x) * 4;
                if f.buffer[s + 3] != 0 {
                    let t = ((y + f.top as usize) * w + x + f.left as usize) * 4;
                    canvas[t..t + 4].copy_from_slice(&f.buffer[s..s + 4]);
                }
            }
        }
        n += 1;
    }
    (w as u32, h as u32, n, canvas)
}

#[test]
fn episode_gif_decodes_with_bounded_frames_size_and_the_last_frame() {
    let (bytes, info, _, last) = animate(24);
    let (w, h, n, canvas) = decode(&bytes);
    assert_eq!((w, h), (info.width, info.height));
    assert_eq!(w.max(h), 400, "longer side is max_pixels");
    assert_eq!(n, info.frames);
    assert!(n > 1 && n <= 24, "{n} frames");
    assert!(info.every_steps > 1, "a long episode is decimated");
    assert_eq!(info.bytes, bytes.len());
    assert!(bytes.len() < 2_000_000, "{} bytes", bytes.len());
    // The composed delta frames give the last picture, up to quantisation.
    assert_eq!(canvas.len(), last.len());
    let diff: u64 = canvas
        .iter()
        .zip(&last)
        .map(|(a, b)| a.abs_diff(*b) as u64)
        .sum();
    let mean = diff as f64 / canvas.len() as f64;
    assert!(mean < 4.0, "mean channel error {mean}");
    assert!(canvas.chunks_exact(4).all(|p| p[3] == 255), "opaque");
}

#[test]
fn animation_is_deterministic_and_leaves_the_record_unchanged() {
    let (a, ia, rec_a, _) = animate(150);
    let (b, _, rec_b, _) = animate(150);
    assert_eq!(a, b, "same seed, same GIF bytes");
    assert_eq!(rec_a, rec_b);
    assert!(ia.frames > 1 && ia.frames <= 150);
    // The plain runner gives the same record.
    let mut cfg = TopoNavConfig::default();
    cfg.sim.scenario.size = 20.0;
    let world = Arc::new(Scenario::Open.generate(11, &cfg.sim).unwrap());
    let mut env = Env::new(world, cfg.sim.clone()).unwrap();
    let mut agent = make_agent("toponav-heuristic", &cfg, &toponav_eval::Models::new()).unwrap();
    let id = EpisodeId {
        scenario: "open".into(),
        world_seed: 11,
        pair: 0,
        episode_seed: episode_seed(11, 0),
    };
    let rec = run_episode(&mut env, agent.as_mut(), &id).unwrap();
    assert_eq!(serde_json::to_string(&rec).unwrap(), rec_a);
}

#[test]
fn an_animator_without_frames_is_an_error() {
    let cfg = TopoNavConfig::default();
    let world = Arc::new(Scenario::Open.generate(11, &cfg.sim).unwrap());
    let env = Env::new(world, cfg.sim.clone()).unwrap();
    let anim = EpisodeAnimator::new(AnimationOptions::default());
    assert_eq!(anim.frame_count(), 0);
    assert!(anim.encode(&env).is_err());
}
