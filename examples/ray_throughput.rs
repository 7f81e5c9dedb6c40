//! Rays per second on one thread, one ray at a time (`Accel::closest_hit`, `Accel::unoccluded`)
//! against batches (`Accel::closest_hits`, `Accel::unoccluded_many`), and a check that both give
//! every ray the same answer. docs/performance.md quotes it.
//!
//!     cargo run --release --example ray_throughput -- SCENE.gltf [RAYS] [TRIANGLES] [--camera] [--dump FILE]
//!
//! - Path-like rays (the default): each leaves a random point of a random triangle in a random
//!   direction of the hemisphere its face normal points into; the shadow rays are the same rays
//!   cut to a random length up to the scene's size.
//! - `--camera`: the rays of a 256 × 256 image from the scene's first camera (the framing camera
//!   `unweave render` uses when it has none), one jittered ray per pixel, row by row and repeated
//!   until RAYS; the shadow rays leave the points they hit toward a fixed direction (a sun).
//! - TRIANGLES keeps only the scene's first that many triangles, to measure where batches start
//!   to pay as a BVH outgrows the caches (on the 1 M-triangle spheres, whole spheres are
//!   consecutive).
//! - `--dump FILE` writes the rays to FILE (origin, direction) and the shadow rays to
//!   FILE.shadow (origin, direction, t_max), little-endian f32 in world units, for
//!   `tools/embree_rays.py` to trace the same rays through Mitsuba 3's Embree.

use glam::{Vec2, Vec3};
use std::time::Instant;
use unweave::accel::Accel;
use unweave::scene::Scene;

const USAGE: &str = "usage: ray_throughput SCENE.gltf [RAYS] [TRIANGLES] [--camera] [--dump FILE]";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut positional = Vec::new();
    let (mut camera_rays, mut dump) = (false, None);
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--camera" => camera_rays = true,
            "--dump" => dump = Some(args.next().ok_or(USAGE)?),
            _ => positional.push(arg),
        }
    }
    let mut positional = positional.into_iter();
    let path = positional.next().ok_or(USAGE)?;
    let n: usize = positional.next().map_or(Ok(400_000), |s| s.parse())?;
    let mut scene = Scene::load(std::path::Path::new(&path))?;
    if let Some(kept) = positional.next() {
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
    let (lo, hi) = scene
        .positions
        .iter()
        .fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    let size = (hi - lo).length();
    let mut rays = Vec::with_capacity(n);
    if camera_rays && !scene.triangles.is_empty() {
        let film = scene.camera(None)?.film_rays(1.0);
        let side = 256;
        'image: loop {
            for y in 0..side {
                for x in 0..side {
                    if rays.len() == n {
                        break 'image;
                    }
                    let ndc = Vec2::new(
                        (x as f32 + rnd()) / side as f32 * 2.0 - 1.0,
                        1.0 - (y as f32 + rnd()) / side as f32 * 2.0,
                    );
                    rays.push(film.ray(ndc));
                }
            }
        }
    }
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
    let first_hits: Vec<_> = rays
        .iter()
        .map(|&(o, d)| accel.closest_hit(o, d, f32::INFINITY))
        .collect();
    let hit_count = first_hits.iter().flatten().count();
    let segments: Vec<(Vec3, Vec3, f32)> = if camera_rays {
        let sun = Vec3::new(0.4, 0.8, 0.45).normalize();
        rays.iter()
            .zip(&first_hits)
            .filter_map(|(&(o, d), hit)| {
                let hit = (*hit)?;
                let [a, b, c] =
                    scene.triangles[hit.triangle as usize].map(|v| scene.positions[v as usize]);
                let n = (b - a).cross(c - a).normalize_or_zero();
                let n = if n.dot(d) > 0.0 { -n } else { n };
                Some((o + d * hit.t + n * 1e-4 * size, sun, size))
            })
            .collect()
    } else {
        rays.iter().map(|&(o, d)| (o, d, rnd() * size)).collect()
    };
    println!(
        "{path}: {} triangles, {} {} rays ({:.0} % hit), {} shadow rays, BVH {:.1} MiB, {} cache (prefers batches: {})",
        scene.triangles.len(),
        rays.len(),
        if camera_rays { "camera" } else { "path-like" },
        100.0 * hit_count as f64 / rays.len().max(1) as f64,
        segments.len(),
        accel.traversal_bytes() as f64 / f64::from(1 << 20),
        if accel.prefers_batches() {
            "beyond"
        } else {
            "in"
        },
        accel.prefers_batches()
    );
    if let Some(file) = dump {
        let floats = |values: &mut dyn Iterator<Item = f32>| -> Vec<u8> {
            values.flat_map(f32::to_le_bytes).collect()
        };
        std::fs::write(
            &file,
            floats(
                &mut rays
                    .iter()
                    .flat_map(|(o, d)| [o.x, o.y, o.z, d.x, d.y, d.z]),
            ),
        )?;
        std::fs::write(
            format!("{file}.shadow"),
            floats(
                &mut segments
                    .iter()
                    .flat_map(|(o, d, t)| [o.x, o.y, o.z, d.x, d.y, d.z, *t]),
            ),
        )?;
        println!("wrote {file} and {file}.shadow");
    }
    let mut batched = vec![None; rays.len()];
    let mut batched_free = vec![false; segments.len()];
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
            100.0 * free as f64 / segments.len().max(1) as f64,
            segments.len() as f64 / single_s / 1e6,
            segments.len() as f64 / batched_s / 1e6,
            single_s / batched_s
        );
    }
    Ok(())
}
