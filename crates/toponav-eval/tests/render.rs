//! Integration tests for the top-down episode picture.

use tiny_skia::Pixmap;
use toponav_core::{Pose2, Vec2};
use toponav_eval::viz::render::{
    obstacle_rgb, render, save_png, EpisodePicture, NodeStyle, Overlay, View, GROUND_RGB, WALL_RGB,
};
use toponav_sim::coverage::FreeMask;
use toponav_sim::world::{
    Appearance, CellLayer, Circle, HeightField, Hill, Landmark, ObjectClass, Polygon, World,
};

fn tree(color: [f32; 3]) -> Appearance {
    Appearance {
        class: ObjectClass::Tree,
        color,
        height: 5.0,
        texture: 0,
        texture_scale: 1.0,
    }
}

/// 20 m x 10 m: a tree at (5, 5), a wall block at (15, 5).
fn small_world() -> World {
    let circle = Circle {
        center: Vec2::new(5.0, 5.0),
        radius: 1.0,
        landmark: Some(0),
    };
    let landmark = Landmark {
        id: 0,
        position: circle.center,
        radius: 1.0,
        appearance: tree([0.2, 0.6, 0.2]),
    };
    let wall = Polygon::rectangle(Vec2::new(15.0, 5.0), 0.5, 3.0, 0.0, None);
    World::new(
        "t",
        Vec2::new(0.0, 0.0),
        Vec2::new(20.0, 10.0),
        vec![circle],
        vec![wall],
        vec![landmark],
        None,
        None,
    )
}

fn straight_trajectory() -> Vec<Pose2> {
    (0..=170)
        .map(|i| Pose2::new(1.0 + 0.1 * i as f64, 2.0, 0.0))
        .collect()
}

fn picture<'a>(world: &'a World, trajectory: &'a [Pose2]) -> EpisodePicture<'a> {
    EpisodePicture {
        world,
        mask: None,
        seen: &[],
        trajectory,
        start: Pose2::new(1.0, 2.0, 0.0),
        goal: Vec2::new(18.0, 8.0),
        goal_radius: 0.5,
        shortest_path: None,
        overlay: None,
        robot_radius: 0.3,
    }
}

fn rgb_at(pm: &Pixmap, view: &View, p: Vec2) -> [u8; 3] {
    let (x, y) = view.to_px(p);
    let c = pm.pixel(x as u32, y as u32).expect("inside the image");
    assert_eq!(c.alpha(), 255);
    [c.red(), c.green(), c.blue()]
}

#[test]
fn picture_has_bounded_size_and_arena_aspect() {
    let w = small_world();
    let t = straight_trajectory();
    let p = picture(&w, &t);
    let pm = render(&p, 400);
    assert_eq!(pm.width(), 400);
    assert!((200..=215).contains(&pm.height()), "{}", pm.height());
    let v = View::fit(&p, 400);
    assert_eq!((v.width, v.height), (pm.width(), pm.height()));
}

#[test]
fn goal_obstacles_and_trajectory_have_their_colours() {
    let w = small_world();
    let t = straight_trajectory();
    let p = picture(&w, &t);
    let pm = render(&p, 400);
    let v = View::fit(&p, 400);
    let g = rgb_at(&pm, &v, p.goal);
    assert!(g[0] > 180 && g[1] < 90 && g[2] < 90, "goal not red: {g:?}");
    let tree = rgb_at(&pm, &v, Vec2::new(5.0, 5.0));
    assert_eq!(tree, obstacle_rgb(&w, Some(0)));
    assert_eq!(tree, [51, 153, 51]);
    assert_eq!(rgb_at(&pm, &v, Vec2::new(15.0, 5.0)), WALL_RGB);
    assert_ne!(rgb_at(&pm, &v, Vec2::new(10.0, 2.0)), GROUND_RGB);
    // Away from everything the ground shows.
    assert_eq!(rgb_at(&pm, &v, Vec2::new(10.0, 7.0)), GROUND_RGB);
}

#[test]
fn seen_area_is_tinted_blue() {
    let w = small_world();
    let t = straight_trajectory();
    let mask = FreeMask::new(&w, 0.5);
    let seen: Vec<bool> = (0..mask.free.len())
        .map(|i| i % mask.nx < mask.nx / 2)
        .collect();
    let mut p = picture(&w, &t);
    p.mask = Some(&mask);
    p.seen = &seen;
    let pm = render(&p, 400);
    let v = View::fit(&p, 400);
    let c = rgb_at(&pm, &v, Vec2::new(3.0, 8.0));
    assert!(c[2] > c[0], "not bluish: {c:?}");
    assert_eq!(rgb_at(&pm, &v, Vec2::new(12.0, 8.0)), GROUND_RGB);
}

#[test]
fn hills_are_shaded_and_map_cells_are_dark() {
    let min = Vec2::new(0.0, 0.0);
    let max = Vec2::new(20.0, 10.0);
    let hill = Hill {
        center: Vec2::new(5.0, 5.0),
        height: 3.0,
        sigma: 1.5,
    };
    let terrain = HeightField::new(min, max, 0.25, vec![hill], 0.5);
    let mut blocked = vec![false; 40 * 20];
    blocked[10 * 40 + 30] = true; // cell (30, 10): world (15.25, 5.25)
    let cells = CellLayer {
        origin: Pose2::new(0.0, 0.0, 0.0),
        resolution: 0.5,
        width: 40,
        height: 20,
        blocked,
    };
    let w = World::new(
        "t",
        min,
        max,
        vec![],
        vec![],
        vec![],
        Some(terrain),
        Some(cells),
    );
    let p = picture(&w, &[]);
    let pm = render(&p, 400);
    let v = View::fit(&p, 400);
    let top = rgb_at(&pm, &v, Vec2::new(5.0, 5.0));
    assert!(top.iter().zip(GROUND_RGB).all(|(&a, b)| a < b), "{top:?}");
    assert_eq!(rgb_at(&pm, &v, Vec2::new(15.25, 5.25)), WALL_RGB);
}

#[test]
fn save_png_writes_png_atomically() {
    let w = small_world();
    let t = straight_trajectory();
    let pm = render(&picture(&w, &t), 200);
    let dir = std::env::temp_dir().join(format!("toponav_render_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("episode.png");
    save_png(&pm, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(&[0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a]));
    assert!(!dir.join("episode.png.tmp").exists());
    let back = Pixmap::decode_png(&bytes).unwrap();
    assert_eq!((back.width(), back.height()), (pm.width(), pm.height()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn empty_trajectory_and_nan_poses_do_not_panic() {
    let w = small_world();
    let nan = f64::NAN;
    let mut p = picture(&w, &[]);
    render(&p, 300);
    let t = [
        Pose2::new(nan, 1.0, 0.0),
        Pose2::new(2.0, 2.0, nan),
        Pose2::new(3.0, 2.0, 0.0),
        Pose2::new(f64::INFINITY, 2.0, 0.0),
        Pose2::new(4.0, 3.0, 0.0),
    ];
    let path = [
        Vec2::new(1.0, 1.0),
        Vec2::new(nan, 2.0),
        Vec2::new(3.0, 3.0),
    ];
    let nodes = [
        (Vec2::new(nan, 1.0), NodeStyle::Landmark),
        (Vec2::new(2.0, 2.0), NodeStyle::Frontier),
    ];
    let edges = [(Vec2::new(nan, 0.0), Vec2::new(1.0, 1.0))];
    let subgoals = [Vec2::new(1.0, nan), Vec2::new(6.0, 6.0)];
    p.trajectory = &t;
    p.start = Pose2::new(nan, nan, nan);
    p.goal = Vec2::new(nan, 1.0);
    p.goal_radius = nan;
    p.robot_radius = nan;
    p.shortest_path = Some(&path);
    p.overlay = Some(Overlay {
        nodes: &nodes,
        edges: &edges,
        subgoals: &subgoals,
    });
    let pm = render(&p, 300);
    assert_eq!(pm.width(), 300);
}

#[test]
fn degenerate_tiny_and_huge_arenas_stay_bounded() {
    let t = straight_trajectory();
    let cases = [
        (Vec2::new(0.0, 0.0), Vec2::new(0.0, 0.0)),
        (Vec2::new(5.0, 5.0), Vec2::new(-5.0, -5.0)),
        (Vec2::new(f64::NAN, 0.0), Vec2::new(1.0, f64::INFINITY)),
        (Vec2::new(0.0, 0.0), Vec2::new(1e-6, 1e-6)),
        (Vec2::new(-1e9, -1e9), Vec2::new(1e9, 1e9)),
        (Vec2::new(-1e308, -1e308), Vec2::new(1e308, 1e308)),
        (Vec2::new(0.0, 0.0), Vec2::new(1000.0, 1.0)),
    ];
    for (min, max) in cases {
        // World::new sizes its spatial index by the arena; set the bounds after.
        let mut w = World::with_shapes(Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0), vec![], vec![]);
        (w.min, w.max) = (min, max);
        for (traj, px) in [(&t[..], 0u32), (&t[..], 1), (&[][..], 64), (&t[..], 300)] {
            let pm = render(&picture(&w, traj), px);
            let long = px.clamp(1, toponav_eval::viz::render::MAX_SIDE);
            assert!(pm.width().max(pm.height()) <= long, "{min:?} {max:?} {px}");
        }
    }
    // An absurd size request is capped; a thin arena keeps the picture small.
    let mut w = World::with_shapes(Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0), vec![], vec![]);
    w.max = Vec2::new(1000.0, 1.0);
    let pm = render(&picture(&w, &t), 100_000);
    assert_eq!(pm.width(), toponav_eval::viz::render::MAX_SIDE);
    assert!(pm.height() < 64, "{}", pm.height());
}

#[test]
fn large_world_with_many_obstacles_and_overlay_renders() {
    let mut circles = Vec::new();
    let mut landmarks = Vec::new();
    for i in 0..5000u32 {
        let x = 2.0 + (i % 70) as f64 * 2.8;
        let y = 2.0 + (i / 70) as f64 * 2.7;
        circles.push(Circle {
            center: Vec2::new(x, y),
            radius: 0.4,
            landmark: Some(i),
        });
        landmarks.push(Landmark {
            id: i,
            position: Vec2::new(x, y),
            radius: 0.4,
            appearance: tree([0.2, 0.5, 0.2]),
        });
    }
    let polygons = (0..50)
        .map(|i| {
            Polygon::wall(
                Vec2::new(4.0 * i as f64, 1.0),
                Vec2::new(4.0 * i as f64 + 2.0, 1.0),
                0.3,
            )
        })
        .collect();
    let w = World::new(
        "big",
        Vec2::new(0.0, 0.0),
        Vec2::new(200.0, 200.0),
        circles,
        polygons,
        landmarks,
        None,
        None,
    );
    let mask = FreeMask::new(&w, 0.5);
    let seen = vec![true; mask.free.len()];
    let traj: Vec<Pose2> = (0..20_000)
        .map(|i| {
            let s = i as f64 * 0.01;
            Pose2::new(
                100.0 + 80.0 * (s * 0.05).cos(),
                100.0 + 80.0 * (s * 0.07).sin(),
                s,
            )
        })
        .collect();
    let nodes: Vec<(Vec2, NodeStyle)> = traj
        .iter()
        .step_by(500)
        .map(|q| (q.position(), NodeStyle::Landmark))
        .collect();
    let edges: Vec<(Vec2, Vec2)> = nodes.windows(2).map(|w| (w[0].0, w[1].0)).collect();
    let path: Vec<Vec2> = traj.iter().step_by(100).map(Pose2::position).collect();
    let mut p = picture(&w, &traj);
    p.mask = Some(&mask);
    p.seen = &seen;
    p.shortest_path = Some(&path);
    let subgoals = [Vec2::new(50.0, 50.0), Vec2::new(150.0, 150.0)];
    p.overlay = Some(Overlay {
        nodes: &nodes,
        edges: &edges,
        subgoals: &subgoals,
    });
    let pm = render(&p, 800);
    assert_eq!((pm.width(), pm.height()), (800, 800));
}
