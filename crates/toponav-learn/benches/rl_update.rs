//! One h-DQN learning step on the reference Q-network: MLP 64-256-256-7,
//! batch 128, Adam lr 1e-4, Huber loss, target forward on the next states
//! (`cargo bench -p toponav-learn --bench rl_update`). Also the parts:
//! the online forward of a batch and a single-state forward (acting).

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
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
