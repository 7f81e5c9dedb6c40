//! Closest-hit rays per second on one thread, one ray at a time (`Accel::closest_hit`) against
//! batches (`Accel::closest_hits`), for path-like rays: each leaves a random point of a random
//! triangle in a random direction of the hemisphere its face normal points into. Also checks that
//! both give every ray the same hit. docs/performance.md quotes it.
//!
//!     cargo run --release --example ray_throughput -- SCENE.gltf [RAYS]

use glam::Vec3;
use std::time::Instant;
use unweave::accel::Accel;
use unweave::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: ray_throughput SCENE.gltf [RAYS]")?;
    let n: usize = args.next().map_or(Ok(400_000), |s| s.parse())?;
    let scene = Scene::load(std::path::Path::new(&path))?;
    let accel = Accel::build(&scene.positions, &scene.triangles);
    // xorshift64: reproducible rays without a dependency.
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut rays = Vec::with_capacity(n);
    while rays.len() < n && !scene.triangles.is_empty() {
        let i = ((rnd() * scene.triangles.len() as f32) as usize).min(scene.triangles.len() - 1);
        let [a, b, c] = scene.triangles[i].map(|v| scene.positions[v as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero();
        if normal == Vec3::ZERO {
            continue;
        }
        let (u, v) = (rnd(), rnd());
        let (u, v) = if u + v > 1.0 {
            (1.0 - u, 1.0 - v)
        } else {
            (u, v)
        };
        let p = a + u * (b - a) + v * (c - a);
        let d = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize_or(normal);
        let d = if d.dot(normal) < 0.0 { -d } else { d };
        rays.push((p + normal * 1e-4, d));
    }
    println!(
        "{path}: {} triangles, {} rays, BVH {} in cache (prefers batches: {})",
        scene.triangles.len(),
        rays.len(),
        if accel.prefers_batches() { "not" } else { "" },
        accel.prefers_batches()
    );
    let mut batched = vec![None; rays.len()];
    for round in 0..5 {
        let t = Instant::now();
        let single: Vec<_> = rays
            .iter()
            .map(|&(o, d)| accel.closest_hit(o, d, f32::INFINITY))
            .collect();
        let single_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        accel.closest_hits(&rays, &mut batched);
        let batched_s = t.elapsed().as_secs_f64();
        let differ = single.iter().zip(&batched).filter(|(a, b)| a != b).count();
        println!(
            "round {round}: one at a time {:.2} M rays/s, batched {:.2} M rays/s ({:.2}×); {differ} rays differ",
            rays.len() as f64 / single_s / 1e6,
            rays.len() as f64 / batched_s / 1e6,
            single_s / batched_s
        );
    }
    Ok(())
}
