//! The reference update rate (`learn.updates_per_s.reference_mlp` of
//! `toponav bench`) runs and is printed: MLP 64-256-256-7, batch 128,
//! Adam, Huber loss, target forward on the next states.

#[test]
fn reference_update_rate_is_measured() {
    let steps = 100;
    let rate = toponav_learn::rl::reference_update_rate(steps);
    println!(
        "reference MLP 64-256-256-7, batch 128: {rate:.0} updates/s ({:.3} ms per update, {steps} updates)",
        1e3 / rate
    );
    assert!(rate.is_finite() && rate > 1.0, "{rate}");
}
