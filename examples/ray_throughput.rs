//! Rays per second on one thread, one ray at a time (`Accel::closest_hit`, `Accel::unoccluded`)
//! against batches (`Accel::closest_hits`, `Accel::unoccluded_many`), for path-like rays: each
//! leaves a random point of a random triangle in a random direction of the hemisphere its face
//! normal points into; the shadow rays are the same rays cut to a random length up to the
//! scene's size. Also checks that both give every ray the same answer. docs/performance.md
//! quotes it.
//!
//!     cargo run --release --example ray_throughput -- SCENE.gltf [RAYS] [TRIANGLES]
//!
//! TRIANGLES keeps only the scene's first that many triangles, to measure where batches start to
//! pay as a BVH outgrows the caches (on the 1 M-triangle spheres, whole spheres are consecutive).

use glam::Vec3;
use std::time::Instant;
use unweave::accel::Accel;
use unweave::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: ray_throughput SCENE.gltf [RAYS] [TRIANGLES]")?;
    let n: usize = args.next().map_or(Ok(400_000), |s| s.parse())?;
    let mut scene = Scene::load(std::path::Path::new(&path))?;
    if let Some(kept) = args.next() {
        scene.triangles.truncate(kept.parse()?);
    }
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
        "{path}: {} triangles, {} rays, BVH {:.1} MiB, {} cache (prefers batches: {})",
        scene.triangles.len(),
        rays.len(),
        accel.traversal_bytes() as f64 / f64::from(1 << 20),
        if accel.prefers_batches() {
            "beyond"
        } else {
            "in"
        },
        accel.prefers_batches()
    );
    let size = scene
        .positions
        .iter()
        .fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    let size = (size.1 - size.0).length();
    let segments: Vec<(Vec3, Vec3, f32)> =
        rays.iter().map(|&(o, d)| (o, d, rnd() * size)).collect();
    let mut batched = vec![None; rays.len()];
    let mut batched_free = vec![false; rays.len()];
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
        let t = Instant::now();
        let single: Vec<bool> = segments
            .iter()
            .map(|&(o, d, t_max)| accel.unoccluded(o, d, t_max))
            .collect();
        let single_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        accel.unoccluded_many(&segments, &mut batched_free);
        let batched_s = t.elapsed().as_secs_f64();
        let differ = single
            .iter()
            .zip(&batched_free)
            .filter(|(a, b)| a != b)
            .count();
        let free = single.iter().filter(|&&f| f).count();
        println!(
            "         shadow rays ({:.0} % unblocked): one at a time {:.2} M rays/s, batched {:.2} M rays/s ({:.2}×); {differ} rays differ",
            100.0 * free as f64 / segments.len() as f64,
            segments.len() as f64 / single_s / 1e6,
            segments.len() as f64 / batched_s / 1e6,
            single_s / batched_s
        );
    }
    Ok(())
}
