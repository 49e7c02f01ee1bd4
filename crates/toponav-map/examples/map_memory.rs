//! Resident memory of a large topological map (issue 7; run by `bench/run`):
//! RSS of this process (`/proc/self/status`, Linux) before and after
//! building `toponav_map::bench_graph(N, 7)` (default N = 100,000: jittered
//! 2 m lattice, 64-float features, edges to the lattice neighbours). Prints
//! one JSON line.
//!
//! `map_memory [N]`

fn status_kib(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with(key))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let before = status_kib("VmRSS:").unwrap_or(0);
    let t0 = std::time::Instant::now();
    let map = toponav_map::bench_graph(n, 7);
    let build_s = t0.elapsed().as_secs_f64();
    let after = status_kib("VmRSS:").unwrap_or(0);
    let peak_build = status_kib("VmHWM:").unwrap_or(0);
    let (nodes, edges) = (map.len(), map.edge_count());
    let delta = after.saturating_sub(before) * 1024;
    println!(
        "{{\"bench\": \"map_memory\", \"nodes\": {nodes}, \"edges\": {edges}, \"rss_before_kib\": {before}, \"rss_after_kib\": {after}, \"peak_kib\": {peak_build}, \"bytes_per_node\": {:.1}, \"build_s\": {build_s:.3}}}",
        delta as f64 / nodes.max(1) as f64
    );
    std::hint::black_box(&map);
}
