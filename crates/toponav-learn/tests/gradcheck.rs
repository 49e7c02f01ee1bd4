//! Finite-difference checks of every layer's backward pass: the analytic
//! gradient of `L = sum(r * layer(x))` must match central differences, for
//! the parameters and the input.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toponav_learn::nn::*;

fn rand_map(c: usize, h: usize, w: usize, rng: &mut ChaCha8Rng) -> FeatureMap {
    FeatureMap::from_vec(
        c,
        h,
        w,
        (0..c * h * w)
            .map(|_| rng.random_range(-1.0..1.0))
            .collect(),
    )
}

/// Checks `f` (params, input -> (loss, dparams, dinput)) against central
/// differences on a sample of coordinates.
fn check<F>(store: &ParamStore, x: &FeatureMap, f: F)
where
    F: Fn(&[f32], &FeatureMap) -> (f64, Vec<f32>, FeatureMap),
{
    let (_, gp, gx) = f(&store.data, x);
    let eps = 2e-3f32;
    let mut worst = 0.0f64;
    let stride_p = (store.len() / 60).max(1);
    for i in (0..store.len()).step_by(stride_p) {
        let mut p = store.data.clone();
        p[i] += eps;
        let up = f(&p, x).0;
        p[i] -= 2.0 * eps;
        let dn = f(&p, x).0;
        let num = (up - dn) / (2.0 * eps as f64);
        let err = (num - gp[i] as f64).abs() / (num.abs() + gp[i].abs() as f64 + 1e-2);
        assert!(
            err < 0.05,
            "param {i} ({}): numeric {num} analytic {}",
            name(store, i),
            gp[i]
        );
        worst = worst.max(err);
    }
    let stride_x = (x.data.len() / 60).max(1);
    for i in (0..x.data.len()).step_by(stride_x) {
        let mut xx = x.clone();
        xx.data[i] += eps;
        let up = f(&store.data, &xx).0;
        xx.data[i] -= 2.0 * eps;
        let dn = f(&store.data, &xx).0;
        let num = (up - dn) / (2.0 * eps as f64);
        let err = (num - gx.data[i] as f64).abs() / (num.abs() + gx.data[i].abs() as f64 + 1e-2);
        assert!(
            err < 0.05,
            "input {i}: numeric {num} analytic {}",
            gx.data[i]
        );
        worst = worst.max(err);
    }
    eprintln!("worst relative error {worst:.4}");
}

fn name(store: &ParamStore, i: usize) -> String {
    store
        .entries
        .iter()
        .find(|e| i >= e.at.offset && i < e.at.offset + e.at.len)
        .map(|e| e.name.clone())
        .unwrap_or_default()
}

fn weights(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn dot(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| *x as f64 * *y as f64).sum()
}

#[test]
fn conv2d_strided_padded_gradients_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut store = ParamStore::new();
    let conv = Conv2d::new(&mut store, "c", 3, 4, 3, 2, 1, &mut rng);
    store
        .data
        .iter_mut()
        .for_each(|v| *v += rng.random_range(-0.1..0.1));
    let x = rand_map(3, 7, 9, &mut rng);
    check(&store, &x, |p, x| {
        let mut cache = ConvCache::default();
        let y = conv.forward(p, x, &mut cache);
        let r = weights(y.data.len(), 9);
        let mut g = vec![0.0; p.len()];
        let dy = FeatureMap::from_vec(y.c, y.h, y.w, r.clone());
        let dx = conv.backward(p, &mut g, &cache, &dy);
        (dot(&y.data, &r), g, dx)
    });
}

#[test]
fn cbam_gradients_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut store = ParamStore::new();
    let cb = Cbam::new(&mut store, "a", 8, 2, &mut rng);
    store
        .data
        .iter_mut()
        .for_each(|v| *v += rng.random_range(-0.1..0.1));
    let x = rand_map(8, 5, 6, &mut rng);
    check(&store, &x, |p, x| {
        let mut cache = CbamCache::default();
        let y = cb.forward(p, x, &mut cache);
        let r = weights(y.data.len(), 3);
        let mut g = vec![0.0; p.len()];
        let dy = FeatureMap::from_vec(y.c, y.h, y.w, r.clone());
        let dx = cb.backward(p, &mut g, &cache, &dy);
        (dot(&y.data, &r), g, dx)
    });
}

#[test]
fn residual_blocks_with_cbam_and_projection_gradients_match() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for bottleneck in [false, true] {
        let mut store = ParamStore::new();
        let blk = if bottleneck {
            ResBlock::bottleneck(&mut store, "b", 4, 2, 2, Some(2), &mut rng)
        } else {
            ResBlock::basic(&mut store, "b", 4, 6, 2, Some(2), &mut rng)
        };
        // Non-zero alpha so the branch gets gradient.
        store.data[blk.alpha.offset] = 0.7;
        let x = rand_map(4, 6, 7, &mut rng);
        check(&store, &x, |p, x| {
            let mut cache = BlockCache::default();
            let y = blk.forward(p, x, &mut cache);
            let r = weights(y.data.len(), 4);
            let mut g = vec![0.0; p.len()];
            let dy = FeatureMap::from_vec(y.c, y.h, y.w, r.clone());
            let dx = blk.backward(p, &mut g, &cache, &dy);
            (dot(&y.data, &r), g, dx)
        });
    }
}

#[test]
fn linear_and_maxpool_gradients_match() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut store = ParamStore::new();
    let lin = Linear::new(&mut store, "l", 12, 5, false, &mut rng);
    let pool = MaxPool2d {
        k: 3,
        stride: 2,
        pad: 1,
    };
    let x = rand_map(3, 4, 4, &mut rng);
    check(&store, &x, |p, x| {
        let mut am = Vec::new();
        let y = pool.forward(x, &mut am);
        let rows = 1;
        let out = lin.forward(p, &y.data, rows);
        let r = weights(out.len(), 5);
        let mut g = vec![0.0; p.len()];
        let dpool = lin.backward(p, &mut g, &y.data, &r, rows, true).unwrap();
        let dpool = FeatureMap::from_vec(y.c, y.h, y.w, dpool);
        let dx = MaxPool2d::backward((x.c, x.h, x.w), &am, &dpool);
        (dot(&out, &r), g, dx)
    });
}
