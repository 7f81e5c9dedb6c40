//! From a ray hit to what shading needs: position, geometric and shading normals (with normal
//! maps), UVs, and the material's BSDF and emission evaluated for a carrier.

use crate::accel::Hit;
use crate::bsdf::{Bsdf, Clearcoat, Frame, MetalRoughParams, Sheen, ThinFilm};
use crate::scene::{AlphaMode, Iridescence, Material, MaterialModel, Scene, TextureRef};
use crate::spectrum::carrier::{Carrier, ColorContext};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use glam::{Vec2, Vec3, Vec4, Vec4Swizzles};

/// A material's colours prepared for the carrier `C`.
#[derive(Clone, Debug)]
pub struct PreparedMaterial<C: Carrier> {
    pub base_color: C::Color,
    pub emission: C::Color,
    pub conductor: Option<(C::Color, C::Color)>,
    /// Absorption coefficient σ_a per scene unit, from `KHR_materials_volume`.
    pub sigma_a: Option<C::Color>,
    pub specular_color: C::Color,
    /// `KHR_materials_sheen` sheenColorFactor (metallic-roughness only).
    pub sheen_color: Option<C::Color>,
    /// `KHR_materials_diffuse_transmission` diffuseTransmissionColorFactor (metallic-roughness
    /// only).
    pub diffuse_transmission_color: Option<C::Color>,
}

impl<C: Carrier> PreparedMaterial<C> {
    pub fn new(m: &Material, ctx: &ColorContext) -> Self {
        let conductor = match &m.model {
            MaterialModel::Conductor { eta, k } => {
                Some((C::unbounded(ctx, eta), C::unbounded(ctx, k)))
            }
            _ => None,
        };
        let sigma_a = m.attenuation.as_ref().map(|a| {
            // σ_a = −ln(c)/d (KHR_materials_volume), on the uplifted colour in spectral mode.
            let c = C::reflectance(ctx, &a.floored_color());
            (c, a.distance)
        });
        Self {
            base_color: C::reflectance(ctx, &m.base_color),
            emission: C::emission(ctx, &m.emission),
            conductor,
            sigma_a: sigma_a.map(|(c, _)| c),
            specular_color: C::reflectance(ctx, &crate::scene::ColorSpec::rgb(m.specular_color)),
            sheen_color: m
                .sheen
                .as_ref()
                .map(|s| C::reflectance(ctx, &crate::scene::ColorSpec::rgb(s.color))),
            diffuse_transmission_color: m
                .diffuse_transmission
                .as_ref()
                .map(|d| C::reflectance(ctx, &crate::scene::ColorSpec::rgb(d.color))),
        }
    }
}

/// Geometry of a hit point.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    pub p: Vec3,
    /// Unit geometric normal of the front face (counter-clockwise winding).
    pub n_face: Vec3,
    /// Unit geometric normal on the side of the shading normal.
    pub ng: Vec3,
    /// Unit interpolated shading normal, on the same side as `ng`.
    pub ns: Vec3,
    pub uv: [Vec2; 2],
    /// Shading tangent (world, unit) if the mesh has tangents or UVs.
    pub tangent: Option<(Vec3, f32)>,
    pub material: u32,
    pub triangle: u32,
    /// Barycentric coordinates (b1, b2) of the hit on `triangle` (for vertex colours).
    pub bary: Vec2,
}

impl SurfacePoint {
    /// The hit point of `origin + t·dir` (on the triangle); `need_tangent` computes the tangent
    /// frame (normal maps). Inlined: called out of line, its result was copied by wide loads that
    /// stalled on the narrower stores that had just written it (5 % of the Cornell box, perf).
    #[inline(always)]
    pub fn new(scene: &Scene, hit: &Hit, origin: Vec3, dir: Vec3, need_tangent: bool) -> Self {
        let tri = scene.triangles[hit.triangle as usize];
        let [i0, i1, i2] = tri.map(|v| v as usize);
        let (b1, b2) = (hit.b1, hit.b2);
        let b0 = 1.0 - b1 - b2;
        let (p0, p1, p2) = (
            scene.positions[i0],
            scene.positions[i1],
            scene.positions[i2],
        );
        let ng = (p1 - p0).cross(p2 - p0).normalize_or(Vec3::Z);
        let n = b0 * scene.normals[i0] + b1 * scene.normals[i1] + b2 * scene.normals[i2];
        let mut ns = n.normalize_or(ng);
        if ns.dot(ng) < 0.0 {
            // Shading normals on the other side of the winding: trust the normals' side.
            ns = if n == Vec3::ZERO { ng } else { ns };
        }
        let lerp2 = |a: &[Vec2]| b0 * a[i0] + b1 * a[i1] + b2 * a[i2];
        let uv = [lerp2(&scene.uvs), lerp2(&scene.uvs1)];
        let material = scene.triangle_materials[hit.triangle as usize];
        // A clear-coat normal map and anisotropy need the tangent frame even without a base
        // normal map.
        let mat = &scene.materials[material as usize];
        let need_tangent = need_tangent
            || mat.anisotropy.is_some()
            || mat
                .clearcoat
                .as_ref()
                .is_some_and(|c| c.normal_texture.is_some());
        let t4 = if need_tangent {
            b0 * scene.tangents[i0] + b1 * scene.tangents[i1] + b2 * scene.tangents[i2]
        } else {
            glam::Vec4::ZERO
        };
        let tangent = if !need_tangent {
            None
        } else if t4.xyz() != Vec3::ZERO {
            Some((
                t4.xyz().normalize(),
                if scene.tangents[i0].w < 0.0 {
                    -1.0
                } else {
                    1.0
                },
            ))
        } else {
            // From UV derivatives (Lengyel 2001) when the mesh has no TANGENT, in the UV set of
            // the normal texture (glTF 2.0 §3.7.2.1: tangents from "the texture coordinates
            // associated with the normal texture"), or of the clear-coat normal texture when
            // that is the only one.
            let normal_map = mat.normal_texture.as_ref().or_else(|| {
                mat.clearcoat
                    .as_ref()
                    .and_then(|c| c.normal_texture.as_ref())
            });
            let set = if normal_map.is_some_and(|(t, _)| t.tex_coord >= 1) {
                &scene.uvs1
            } else {
                &scene.uvs
            };
            let (e1, e2) = (p1 - p0, p2 - p0);
            let (d1, d2) = (set[i1] - set[i0], set[i2] - set[i0]);
            let det = d1.x * d2.y - d2.x * d1.y;
            if det.abs() > 1e-12 {
                let t = (e1 * d2.y - e2 * d1.y) / det;
                let b = (e2 * d1.x - e1 * d2.x) / det;
                let w = if ng.cross(t).dot(b) < 0.0 { -1.0 } else { 1.0 };
                t.try_normalize().map(|t| (t, w))
            } else {
                None
            }
        };
        Self {
            // From the barycentrics, not `origin + t·dir`: the latter's rounding error grows
            // with the distance travelled (a camera 1000 units from a unit sphere put hit
            // points up to ~6e-5 below the surface, under the ray offset, and mirror rays
            // re-hit their own facet), the former's only with |p| (pbrt-v4 §6.8.5).
            p: {
                let p = b0 * p0 + b1 * p1 + b2 * p2;
                debug_assert!(
                    (p - (origin + dir * hit.t)).length()
                        <= 1e-4 * (1.0 + hit.t + p.abs().max_element()),
                    "hit point off the ray"
                );
                p
            },
            n_face: ng,
            ng: if ns.dot(ng) < 0.0 { -ng } else { ng },
            ns,
            uv,
            tangent,
            material,
            triangle: hit.triangle,
            bary: Vec2::new(b1, b2),
        }
    }

    /// `COLOR_0` interpolated at the point (glTF 2.0 §3.7.2.1, linear RGBA), (1, 1, 1, 1) in a
    /// scene without vertex colours.
    #[inline]
    pub fn vertex_color(&self, scene: &Scene) -> Vec4 {
        if scene.colors.is_empty() {
            return Vec4::ONE;
        }
        let [i0, i1, i2] = scene.triangles[self.triangle as usize].map(|v| v as usize);
        let (b1, b2) = (self.bary.x, self.bary.y);
        let c = &scene.colors;
        // c₀ + b₁(c₁ − c₀) + b₂(c₂ − c₀): exactly c₀ where the three are equal (a constant or
        // all-white COLOR_0 then shades bit for bit like none).
        let (c0, c1, c2) = (c[i0], c[i1], c[i2]);
        (c0 + b1 * (c1 - c0) + b2 * (c2 - c0)).clamp(Vec4::ZERO, Vec4::ONE)
    }

    #[inline]
    pub fn uv_for(&self, r: &TextureRef) -> Vec2 {
        self.uv[(r.tex_coord as usize).min(1)]
    }
}

/// Alpha of the material at the point (glTF 2.0 §3.9.2, §3.9.4): factor × texture alpha ×
/// COLOR_0 alpha.
#[inline]
pub fn alpha(scene: &Scene, m: &Material, sp: &SurfacePoint) -> f32 {
    let mut a = m.base_alpha;
    if let Some(t) = &m.base_color_texture {
        a *= scene.textures[t.texture].lookup(t, sp.uv_for(t), true).w;
    }
    if !scene.colors.is_empty() {
        a *= sp.vertex_color(scene).w;
    }
    a
}

/// The share of light the surface stops at the point: 1 for OPAQUE, 0 or 1 for MASK (below or
/// at least its cutoff), the alpha in [0, 1] for BLEND — which glTF 2.0 §3.9.4 defines as
/// coverage, so that 1 − alpha of the light passes.
#[inline]
pub fn opacity(scene: &Scene, m: &Material, sp: &SurfacePoint) -> f32 {
    match m.alpha {
        AlphaMode::Opaque => 1.0,
        AlphaMode::Mask(cutoff) => f32::from(alpha(scene, m, sp) >= cutoff),
        AlphaMode::Blend => alpha(scene, m, sp).clamp(0.0, 1.0),
    }
}

/// True when a ray passes the point: with probability 1 − [`opacity`], decided by the random
/// `u` in [0, 1) (so always through a MASK cut-out, never through an opaque surface).
#[inline]
pub fn is_transparent(scene: &Scene, m: &Material, sp: &SurfacePoint, u: f32) -> bool {
    m.alpha != AlphaMode::Opaque && u >= opacity(scene, m, sp)
}

/// The BSDF at a point, its shading frame and whether it is a transmissive interface.
pub struct Shading {
    pub bsdf: Bsdf,
    pub frame: Frame,
}

/// The texel of the data texture `t` at `sp`, undecoded (factors, normals, directions).
#[inline(always)]
fn data_texel(scene: &Scene, t: &TextureRef, sp: &SurfacePoint) -> glam::Vec4 {
    scene.textures[t.texture].lookup(t, sp.uv_for(t), false)
}

/// `factor` × the colour texture `texture` at `sp` (sRGB-decoded) × `vertex_rgb` (a linear
/// multiplier: COLOR_0 for the base colour, 1 otherwise), the RGB product uplifted per lane like
/// a reflectance; `factor` alone without a texture and with `vertex_rgb` = 1.
#[inline(always)]
fn tinted_by<C: Carrier>(
    scene: &Scene,
    ctx: &ColorContext,
    factor: SampledSpectrum,
    texture: Option<&TextureRef>,
    vertex_rgb: Vec3,
    sp: &SurfacePoint,
    wl: &SampledWavelengths,
) -> SampledSpectrum {
    let texel = texture.map(|t| {
        scene.textures[t.texture]
            .lookup(t, sp.uv_for(t), true)
            .xyz()
    });
    match (texel, vertex_rgb == Vec3::ONE) {
        (None, true) => factor,
        (Some(rgb), true) => factor * C::reflectance_texel(ctx, rgb, wl),
        (texel, false) => {
            factor * C::reflectance_texel(ctx, texel.unwrap_or(Vec3::ONE) * vertex_rgb, wl)
        }
    }
}

/// Builds the BSDF of material `m` at `sp` seen from direction `wo` (toward the viewer).
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn shade<C: Carrier>(
    scene: &Scene,
    ctx: &ColorContext,
    m: &Material,
    pm: &PreparedMaterial<C>,
    sp: &SurfacePoint,
    wo: Vec3,
    wl: &SampledWavelengths,
) -> Shading {
    // -- textures --
    // glTF 2.0 §3.9.2: COLOR_0 multiplies the base colour (factor × texture).
    let base = tinted_by::<C>(
        scene,
        ctx,
        C::eval(&pm.base_color, wl),
        m.base_color_texture.as_ref(),
        sp.vertex_color(scene).xyz(),
        sp,
        wl,
    );
    let (mut metallic, mut roughness) = (m.metallic, m.roughness);
    if let Some(t) = &m.metallic_roughness_texture {
        let v = data_texel(scene, t, sp);
        roughness *= v.y;
        metallic *= v.z;
    }
    let mut transmission = m.transmission;
    if let Some(t) = &m.transmission_texture {
        transmission *= data_texel(scene, t, sp).x;
    }
    let mut ns = normal_mapped(scene, sp, m.normal_texture.as_ref());
    // A thin-walled transmission (no KHR_materials_volume thickness) bounds no volume.
    let is_interface =
        matches!(m.model, MaterialModel::Dielectric) || (transmission > 0.0 && !m.thin_walled);
    // KHR_materials_clearcoat: the coat has its own normal map, and none when it has no
    // clearcoatNormalTexture (the base's normal map does not apply to it).
    let coat = match (&m.model, &m.clearcoat) {
        (MaterialModel::MetalRough, Some(cc)) => {
            let mut weight = cc.factor;
            if let Some(t) = &cc.texture {
                weight *= data_texel(scene, t, sp).x;
            }
            let mut roughness = cc.roughness;
            if let Some(t) = &cc.roughness_texture {
                roughness *= data_texel(scene, t, sp).y;
            }
            let nc = normal_mapped(scene, sp, cc.normal_texture.as_ref());
            (weight > 0.0).then_some((weight, roughness, nc))
        }
        _ => None,
    };
    let viewer_behind = !is_interface && sp.ng.dot(wo) < 0.0;
    // Opaque surfaces shade on the viewer's side (two-sided); interfaces keep their outside.
    if viewer_behind && ns.dot(wo) < 0.0 {
        ns = -ns;
    } else if viewer_behind {
        ns = -sp.ng;
    }
    // KHR_materials_anisotropy: the frame's `s` axis is the anisotropy direction, where the
    // material has a strength above 0 (elsewhere the frame is what it is without the extension).
    let anisotropy = match (&m.model, &m.anisotropy) {
        (MaterialModel::MetalRough, Some(a)) => anisotropy(scene, a, sp),
        _ => None,
    };
    let frame = match (anisotropy, sp.tangent) {
        (Some((_, dir)), _) => Frame::from_normal_tangent(ns, dir),
        (None, Some((t, _)))
            if tangent_frame(m) && (t - ns * ns.dot(t)).length_squared() > 1e-8 =>
        {
            Frame::from_normal_tangent(ns, t)
        }
        _ => Frame::from_normal(ns),
    };
    let alpha = roughness * roughness;
    let bsdf = match &m.model {
        MaterialModel::Lambertian => Bsdf::diffuse(base),
        MaterialModel::Conductor { .. } => {
            let (eta, k) = pm.conductor.as_ref().expect("prepared with the model");
            Bsdf::conductor(C::eval(eta, wl), C::eval(k, wl), alpha, alpha)
        }
        MaterialModel::Dielectric => {
            let dispersive =
                C::MODE == crate::spectrum::carrier::RenderMode::Spectral && m.ior.is_dispersive();
            let eta = if C::MODE == crate::spectrum::carrier::RenderMode::Spectral {
                m.ior.at(wl.hero_nm())
            } else {
                m.ior.at(crate::scene::RGB_REFERENCE_NM)
            };
            Bsdf::dielectric(eta, alpha, alpha, base, dispersive)
        }
        MaterialModel::MetalRough => {
            let specular_color = C::eval(&pm.specular_color, wl);
            let (dt_factor, dt_color) =
                match (&m.diffuse_transmission, &pm.diffuse_transmission_color) {
                    (Some(dt), Some(color)) => {
                        diffuse_transmission::<C>(scene, ctx, dt, color, sp, wl)
                    }
                    _ => (0.0, SampledSpectrum::ONE),
                };
            Bsdf::metal_rough(&MetalRoughParams {
                base_color: base,
                metallic,
                roughness,
                ior: m.ior.at(
                    if C::MODE == crate::spectrum::carrier::RenderMode::Spectral {
                        wl.hero_nm()
                    } else {
                        crate::scene::RGB_REFERENCE_NM
                    },
                ),
                transmission,
                dispersive: C::MODE == crate::spectrum::carrier::RenderMode::Spectral
                    && m.ior.is_dispersive(),
                thin_walled: m.thin_walled,
                specular_factor: m.specular_factor,
                specular_color,
                clearcoat: coat.map(|(weight, roughness, nc)| {
                    let nc = if viewer_behind { -nc } else { nc };
                    let nc_local = frame.to_local(nc);
                    // A coat normal on the far side of the shading normal: use the latter.
                    let nc_local = if nc_local.z > 1e-4 { nc_local } else { Vec3::Z };
                    Clearcoat::new(weight, roughness, nc_local)
                }),
                thin_film: m
                    .iridescence
                    .as_ref()
                    .map(|ir| thin_film::<C>(scene, ctx, ir, sp, wl)),
                sheen: match (&m.sheen, &pm.sheen_color) {
                    (Some(sh), Some(color)) => Some(sheen::<C>(scene, ctx, sh, color, sp, wl)),
                    _ => None,
                },
                anisotropy: anisotropy.map_or(0.0, |(strength, _)| strength),
                diffuse_transmission: dt_factor,
                diffuse_transmission_color: dt_color,
            })
        }
    };
    Shading { bsdf, frame }
}

/// True when the shading frame follows the surface tangent without anisotropy: the material
/// has a normal map or a clear-coat normal map (what [`SurfacePoint::new`] computes the tangent
/// for besides anisotropy; a frame turned about the normal changes nothing but the samples).
#[inline]
fn tangent_frame(m: &Material) -> bool {
    m.normal_texture.is_some()
        || m.clearcoat
            .as_ref()
            .is_some_and(|c| c.normal_texture.is_some())
}

/// `KHR_materials_anisotropy` at `sp`: the strength (anisotropyStrength × texture B) and the
/// world direction of increased roughness, `cos r · T + sin r · B` for rotation r, or with a
/// texture its normalised `(2 RG − 1)` rotated by r, in the tangent frame of the glTF 2.0
/// specification (`B = (N × T) · w`, N the interpolated normal). `None` at strength 0. Without
/// a tangent (no TANGENT nor UVs) the arbitrary but continuous `s`, `t` axes of
/// [`Frame::from_normal`] stand for T and B (the loader warns). A texel direction of length 0
/// leaves the rotated tangent.
#[inline(never)]
fn anisotropy(
    scene: &Scene,
    a: &crate::scene::Anisotropy,
    sp: &SurfacePoint,
) -> Option<(f32, Vec3)> {
    let (sin_r, cos_r) = a.rotation_rad.sin_cos();
    let (mut strength, mut dir) = (a.strength, Vec2::new(cos_r, sin_r));
    if let Some(t) = &a.texture {
        let v = data_texel(scene, t, sp);
        strength *= v.z;
        if let Some(d) = (Vec2::new(v.x, v.y) * 2.0 - Vec2::ONE).try_normalize() {
            // mat2(cos r, sin r, −sin r, cos r) · d (column-major: rotation by +r).
            dir = Vec2::new(cos_r * d.x - sin_r * d.y, sin_r * d.x + cos_r * d.y);
        }
    }
    if strength <= 0.0 {
        return None;
    }
    let ns = sp.ns;
    let tb = sp.tangent.and_then(|(tangent, sign)| {
        let t = (tangent - ns * ns.dot(tangent)).try_normalize()?;
        Some((t, ns.cross(t) * sign))
    });
    let (t, b) = tb.unwrap_or_else(|| {
        let f = Frame::from_normal(ns);
        (f.s, f.t)
    });
    Some((strength.min(1.0), t * dir.x + b * dir.y))
}

/// `KHR_materials_iridescence` at `sp`: factor × texture R, thickness from minimum to maximum
/// by the thickness texture's G (the maximum without one), and the wavelength of each lane — the
/// path's four wavelengths, or in RGB mode the dominant wavelengths of the working primaries.
#[inline(never)]
fn thin_film<C: Carrier>(
    scene: &Scene,
    ctx: &ColorContext,
    ir: &Iridescence,
    sp: &SurfacePoint,
    wl: &SampledWavelengths,
) -> ThinFilm {
    let channel = |t: &TextureRef, c: usize| data_texel(scene, t, sp)[c];
    let factor = ir.factor * ir.texture.as_ref().map_or(1.0, |t| channel(t, 0));
    let thickness_nm = match &ir.thickness_texture {
        Some(t) => {
            let g = channel(t, 1);
            ir.thickness_min_nm + (ir.thickness_max_nm - ir.thickness_min_nm) * g
        }
        None => ir.thickness_max_nm,
    };
    ThinFilm {
        factor,
        ior: ir.ior,
        thickness_nm,
        lambda_nm: if C::MODE == crate::spectrum::carrier::RenderMode::Spectral {
            wl.lambda_nm
        } else {
            ctx.rgb_lane_nm
        },
    }
}

/// `KHR_materials_sheen` at `sp`: sheenColorFactor × sheenColorTexture.rgb (sRGB-encoded, a
/// colour: uplifted per lane like the base colour) and sheenRoughnessFactor ×
/// sheenRoughnessTexture.a.
#[inline(never)]
fn sheen<C: Carrier>(
    scene: &Scene,
    ctx: &ColorContext,
    sh: &crate::scene::Sheen,
    color: &C::Color,
    sp: &SurfacePoint,
    wl: &SampledWavelengths,
) -> Sheen {
    let c = tinted_by::<C>(
        scene,
        ctx,
        C::eval(color, wl),
        sh.color_texture.as_ref(),
        Vec3::ONE,
        sp,
        wl,
    );
    let mut roughness = sh.roughness;
    if let Some(t) = &sh.roughness_texture {
        roughness *= data_texel(scene, t, sp).w;
    }
    Sheen::new(c, roughness)
}

/// `KHR_materials_diffuse_transmission` at `sp`: diffuseTransmissionFactor ×
/// diffuseTransmissionTexture.a, and diffuseTransmissionColorFactor ×
/// diffuseTransmissionColorTexture.rgb (sRGB-encoded, a colour: uplifted per lane like the base
/// colour).
#[inline(never)]
fn diffuse_transmission<C: Carrier>(
    scene: &Scene,
    ctx: &ColorContext,
    dt: &crate::scene::DiffuseTransmission,
    color: &C::Color,
    sp: &SurfacePoint,
    wl: &SampledWavelengths,
) -> (f32, SampledSpectrum) {
    let mut factor = dt.factor;
    if let Some(t) = &dt.texture {
        factor *= data_texel(scene, t, sp).w;
    }
    let c = tinted_by::<C>(
        scene,
        ctx,
        C::eval(color, wl),
        dt.color_texture.as_ref(),
        Vec3::ONE,
        sp,
        wl,
    );
    (factor, c)
}

/// The interpolated shading normal of `sp`, perturbed by the tangent-space normal map `normal`
/// (glTF 2.0 §3.9.3: `(2 texel − 1) · (scale, scale, 1)`, in the tangent frame) when it is given
/// and the point has a tangent.
#[inline]
fn normal_mapped(scene: &Scene, sp: &SurfacePoint, normal: Option<&(TextureRef, f32)>) -> Vec3 {
    let ns = sp.ns;
    if let (Some((t, scale)), Some((tangent, sign))) = (normal, sp.tangent) {
        let v = data_texel(scene, t, sp);
        let local = Vec3::new(
            (2.0 * v.x - 1.0) * scale,
            (2.0 * v.y - 1.0) * scale,
            2.0 * v.z - 1.0,
        );
        let tt = (tangent - ns * ns.dot(tangent)).normalize_or_zero();
        if tt != Vec3::ZERO {
            let bt = ns.cross(tt) * sign;
            let mapped = (tt * local.x + bt * local.y + ns * local.z).normalize_or_zero();
            if mapped != Vec3::ZERO {
                return mapped;
            }
        }
    }
    ns
}

/// Emitted radiance at a point toward `wo` (world, unit, pointing away from the surface;
/// luminance-normalised carrier units). Under a `KHR_materials_clearcoat` coat the emission is
/// darkened by the coat's Fresnel reflectance toward `wo`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn emitted<C: Carrier>(
    scene: &Scene,
    ctx: &ColorContext,
    m: &Material,
    pm: &PreparedMaterial<C>,
    sp: &SurfacePoint,
    front_facing: bool,
    wo: Vec3,
    wl: &SampledWavelengths,
) -> SampledSpectrum {
    if !m.is_emissive() || (!front_facing && !m.double_sided) {
        return SampledSpectrum::ZERO;
    }
    let le = match &m.emissive_texture {
        None => C::eval(&pm.emission, wl),
        Some(t) => {
            let rgb = scene.textures[t.texture]
                .lookup(t, sp.uv_for(t), true)
                .xyz();
            C::emission_texel(ctx, rgb * m.emission.rgb, wl)
        }
    };
    match (&m.model, &m.clearcoat) {
        (MaterialModel::MetalRough, Some(cc)) => le * coat_transmittance(scene, cc, sp, wo),
        _ => le,
    }
}

/// `1 − clearcoat · clearcoat_fresnel(|wo·Nc|)`: the share of the emission that leaves through
/// the coat toward `wo` (`KHR_materials_clearcoat`, "Emission").
#[inline(never)]
fn coat_transmittance(
    scene: &Scene,
    cc: &crate::scene::Clearcoat,
    sp: &SurfacePoint,
    wo: Vec3,
) -> f32 {
    let mut weight = cc.factor;
    if let Some(t) = &cc.texture {
        weight *= data_texel(scene, t, sp).x;
    }
    let nc = normal_mapped(scene, sp, cc.normal_texture.as_ref());
    1.0 - weight.clamp(0.0, 1.0) * crate::bsdf::clearcoat_fresnel(nc.dot(wo))
}
