//! One h-DQN learning step on the reference Q-network: MLP 64-256-256-7,
//! batch 128, Adam lr 1e-4, Huber loss, target forward on the next states
//! (`cargo bench -p toponav-learn --bench rl_update`). Also the parts:
//! the online forward of a batch, a single-state forward (acting), the
//! forward keeping activations for training, and the backward pass alone
//! (gradient of a batch's output gradient into the parameters).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use toponav_learn::rl::bench::reference_setup;

fn bench(c: &mut Criterion) {
    let (mut net, batch, settings) = reference_setup(0);
    let mut g = c.benchmark_group("rl_reference_mlp");
    g.throughput(Throughput::Elements(1));
    g.bench_function("update_batch128", |b| {
        b.iter(|| net.update(&batch, &settings))
    });
    g.bench_function("forward_batch128", |b| {
        b.iter(|| net.q_values(&batch.states, batch.rows))
    });
    g.bench_function("forward_1", |b| {
        b.iter(|| net.q_values(&batch.states[..64], 1))
    });
    g.bench_function("forward_cached_batch128", |b| {
        b.iter(|| {
            net.mlp
                .forward_cached(&net.online.data, &batch.states, batch.rows)
        })
    });
    // Backward alone: a fixed cache and output gradient (one taken action
    // per row, as the Huber loss gives), gradients zeroed each time as in
    // `QNet::update`.
    let cache = net
        .mlp
        .forward_cached(&net.online.data, &batch.states, batch.rows);
    let a = net.mlp.outputs();
    let mut dq = vec![0.0f32; batch.rows * a];
    for (i, &act) in batch.actions.iter().enumerate() {
        dq[i * a + act] = ((i as f32 * 0.37).sin()) / batch.rows as f32;
    }
    let mut grads = net.online.zeros();
    g.bench_function("backward_batch128", |b| {
        b.iter(|| {
            grads.fill(0.0);
            net.mlp.backward(&net.online.data, &mut grads, &cache, &dq);
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
