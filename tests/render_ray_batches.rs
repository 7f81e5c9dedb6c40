//! Tracing a row's paths a bounce at a time with batched rays (`RayBatches::Always`, chosen
//! automatically for BVHs too large for the caches) renders bit for bit the image of one path at
//! a time (`RayBatches::Never`): the same bounces in the same order per path, and batched
//! traversal giving every ray the hit (every shadow ray the answer) a single traversal gives it.
//! Checked on scenes that exercise the whole path loop — diffuse interreflection, refraction and
//! volumes, many lights, punctual lights, an environment, alpha masking and blending, clear coat,
//! textures and normal maps — in both carriers, AOVs included.

mod common;

use common::*;
use unweave::integrator::{RayBatches, RenderOutput};
use unweave::scene::Scene;
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

fn bits(v: &[glam::Vec3]) -> Vec<[u32; 3]> {
    v.iter().map(|c| c.to_array().map(f32::to_bits)).collect()
}

fn assert_same(a: &RenderOutput, b: &RenderOutput, what: &str) {
    assert_eq!(bits(&a.rgb), bits(&b.rgb), "{what}: radiance");
    assert_eq!(bits(&a.albedo), bits(&b.albedo), "{what}: albedo");
    assert_eq!(bits(&a.normal), bits(&b.normal), "{what}: normal");
    let scalar = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(scalar(&a.depth), scalar(&b.depth), "{what}: depth");
    assert_eq!(
        scalar(&a.material_id),
        scalar(&b.material_id),
        "{what}: material id"
    );
    assert_eq!(a.invalid_samples, b.invalid_samples, "{what}: invalid");
}

fn check<C: Carrier>(scene: &Scene, name: &str) {
    let render = |ray_batches| {
        render_scene_sized::<C>(
            scene,
            &Options {
                spp: 6,
                ray_batches,
                ..Options::default()
            },
            24,
            16,
        )
    };
    let batched = render(RayBatches::Always);
    let single = render(RayBatches::Never);
    assert!(
        mean_luminance(&single) > 0.0,
        "{name}: a black image tests nothing"
    );
    assert_same(&batched, &single, name);
}

#[test]
fn batched_rays_render_the_same_image() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/");
    for path in [
        "scenes/cornell-box.gltf",
        "tests/scenes/dielectric.gltf",
        "tests/scenes/many-lights.gltf",
        "../shared/data/gltf/LightsPunctualLamp/LightsPunctualLamp.gltf",
        "../shared/data/gltf/ToyCar/ToyCar.gltf",
    ] {
        let scene = Scene::load(std::path::Path::new(&format!("{root}{path}"))).unwrap();
        check::<Spectral>(&scene, path);
        check::<Rgb>(&scene, path);
    }
    // Next-event estimation toward an environment, whose shadow rays reach to infinity.
    let path = "../shared/data/gltf/ToyCar/ToyCar.gltf";
    let mut scene = Scene::load(std::path::Path::new(&format!("{root}{path}"))).unwrap();
    scene.environment = Some(unweave::scene::Environment::Uniform(
        unweave::scene::ColorSpec::rgb(glam::Vec3::new(800.0, 1000.0, 1200.0)),
    ));
    check::<Spectral>(&scene, "ToyCar under a uniform sky");
    check::<Rgb>(&scene, "ToyCar under a uniform sky");
}
