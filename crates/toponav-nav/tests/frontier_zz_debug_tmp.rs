use std::sync::Arc;
use toponav_core::{Agent, EpisodeStart};
use toponav_nav::{DwaConfig, FrontierAgent, FrontierConfig};
use toponav_sim::{Env, Scenario, SimConfig};

#[test]
#[ignore]
fn dbg() {
    let mut cfg = SimConfig::default();
    cfg.scenario.size = std::env::var("SIZE")
        .map(|s| s.parse().unwrap())
        .unwrap_or(20.0);
    if cfg.scenario.size > 30.0 {
        cfg.scenario.pairs_per_world = 5;
    }
    let ws: u64 = std::env::var("WS").map(|s| s.parse().unwrap()).unwrap_or(0);
    let pair: usize = std::env::var("PAIR")
        .map(|s| s.parse().unwrap())
        .unwrap_or(8);
    let world = Arc::new(Scenario::Terrain.generate(ws, &cfg).unwrap());
    let r = &cfg.robot;
    let dwa = DwaConfig {
        v_max: r.v_max,
        v_min: -r.v_reverse_max,
        w_max: r.w_max,
        acc_v: r.acc_v,
        acc_w: r.acc_w,
        robot_radius: r.radius,
        dt: r.dt,
        ..DwaConfig::default()
    };
    let mut a = FrontierAgent::new(FrontierConfig::default(), dwa).unwrap();
    let mut env = Env::new(world.clone(), cfg.clone()).unwrap();
    let seed: u64 = std::env::var("SEED")
        .map(|s| s.parse().unwrap())
        .unwrap_or(ws * 1000 + pair as u64);
    let obs = env.reset(pair, seed).unwrap().clone();
    let sg = env.pair().unwrap();
    eprintln!(
        "start {:?} goal {:?} circles {} polys {} terrain {}",
        sg.start,
        sg.goal,
        world.circles.len(),
        world.polygons.len(),
        world.terrain.is_some()
    );
    a.reset(&EpisodeStart {
        goal: obs.goal,
        goal_radius: 0.5,
        dt: 0.1,
        seed,
    });
    let mut cmd = a.act(&obs);
    let mut k = 0;
    loop {
        let out = env.step(cmd);
        if out.terminated || out.truncated {
            break;
        }
        let o = env.observation().unwrap();
        cmd = a.act(o);
        k += 1;
        if (k % 10 == 0 || out.collided) && std::env::var("QUIET").is_err() {
            let tp = env.true_pose().unwrap();
            eprintln!("t {:.1} true ({:.2},{:.2},{:.2}) odom ({:.2},{:.2}) tgt {:?} goal? {} path {} cmd ({:.2},{:.2}) coll {}", o.time, tp.x, tp.y, tp.theta, o.odom.pose.x, o.odom.pose.y, a.frontier_target(), a.targets_goal(), a.path().len(), cmd.v, cmd.w, out.collided);
        }
    }
    eprintln!("{:?}\n{:?}", env.stats(), a.summary().counters);
    // dump RGB ppm: map state, true obstacles (red tint), trajectory (blue), goal (green)
    let g = a.grid().geom();
    let fr = env.odom_frame().unwrap();
    let traj: Vec<_> = env
        .trajectory()
        .iter()
        .map(|p| fr.inverse_transform(p.position()))
        .collect();
    let mut img = vec![[0u8; 3]; g.nx * g.ny];
    for k in 0..g.len() {
        let c = g.center(k);
        let w = fr.transform(c);
        let mut px = match a.grid().state(k) {
            toponav_nav::frontier::CellState::Unknown => [128, 128, 128],
            toponav_nav::frontier::CellState::Free => [255, 255, 255],
            _ => [0, 0, 0],
        };
        if !world.is_free(w, 0.0) || world.is_steep(w) {
            px[0] = 255;
            px[1] /= 2;
            px[2] /= 2;
        }
        img[k] = px;
    }
    for q in traj {
        if let Some(k) = g.index_of(q) {
            img[k] = [0, 0, 255];
        }
    }
    for q in a.path() {
        if let Some(k) = g.index_of(*q) {
            img[k] = [255, 0, 255];
        }
    }
    let gl = fr.inverse_transform(sg.goal);
    if let Some(k) = g.index_of(gl) {
        img[k] = [0, 255, 0];
    }
    let mut out = format!("P6\n{} {}\n255\n", g.nx, g.ny).into_bytes();
    for y in (0..g.ny).rev() {
        for x in 0..g.nx {
            out.extend_from_slice(&img[y * g.nx + x]);
        }
    }
    std::fs::write("/tmp/fdbg/map.ppm", out).unwrap();
}
