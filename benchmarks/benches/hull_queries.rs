//! Criterion bench: the bottle pieces' bounding-box and support-point queries, answered by
//! `LatheHull` (the colliders' shapes) and by the `ConvexPolyhedron` it wraps (parry's scan), over
//! 1,024 poses of a standing to tilted bottle and 1,024 directions.

use std::hint::black_box;

use bottlegym_env::bottle::BottleShapes;
use bottlegym_env::scene_config::BottleConfig;
use criterion::{Criterion, Throughput, criterion_main};
use rapier3d::prelude::{Pose, Rotation, Vector};

const NAMES: [&str; 4] = ["body", "neck", "bead", "cap"];

/// Uniform draws in [-1, 1) from a fixed xorshift stream.
fn uniform_stream() -> impl FnMut() -> f64 {
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn benches(c: &mut Criterion) {
    let shapes = BottleShapes::build(&BottleConfig::default()).expect("default bottle");
    let mut rnd = uniform_stream();
    // Mostly near upright, as in an episode: tilts up to 0.3 rad, cubed towards zero.
    let poses: Vec<Pose> = (0..1024)
        .map(|_| {
            let tilt = 0.3 * rnd().abs().powi(3);
            let axis = Vector::new(rnd(), rnd(), 0.0).normalize_or_zero();
            let turn = Rotation::from_rotation_z(3.0 * rnd());
            Pose::from_parts(
                Vector::new(rnd(), rnd(), rnd()),
                Rotation::from_axis_angle(axis, tilt) * turn,
            )
        })
        .collect();
    let dirs: Vec<Vector> = (0..1024).map(|_| Vector::new(rnd(), rnd(), rnd())).collect();

    let mut group = c.benchmark_group("hull_queries");
    group.sample_size(20);
    group.throughput(Throughput::Elements(1024));
    for (kind, pieces) in [("lathe", &shapes.collision_pieces), ("parry", &shapes.pieces)] {
        for (name, piece) in NAMES.iter().zip(pieces) {
            group.bench_function(format!("bounding box, {name}, {kind}"), |b| {
                b.iter(|| {
                    poses
                        .iter()
                        .map(|p| piece.compute_aabb(black_box(p)).mins.x)
                        .sum::<f64>()
                })
            });
            let support = piece.as_support_map().expect("a convex piece");
            group.bench_function(format!("support point, {name}, {kind}"), |b| {
                b.iter(|| {
                    dirs.iter()
                        .map(|d| support.local_support_point(black_box(*d)).x)
                        .sum::<f64>()
                })
            });
        }
    }
    group.finish();
}

bottlegym_benchmarks::bench_group!(hull_queries, benches);
criterion_main!(hull_queries);
