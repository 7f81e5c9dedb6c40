//! The pose a glTF file defines for a mesh instance: morph targets, then linear blend skinning.
//!
//! - Morph targets (glTF 2.0 §3.7.2.2, weights from §3.7.4 "Instantiation"): each morphed
//!   attribute is `base + Σᵢ wᵢ·targetᵢ`, for POSITION, NORMAL and TANGENT (its xyz; the
//!   handedness w is not displaced); `wᵢ` from `node.weights`, else `mesh.weights`, else 0.
//!   Displacements apply before skinning and node transforms. TEXCOORD_0, TEXCOORD_1 and
//!   COLOR_0 (which clients MAY morph) are displaced too: a VEC3 colour delta has alpha 0, and the
//!   morphed colour is clamped to [0, 1] ("MUST", §3.7.2.2). Other sets (TEXCOORD_2…, COLOR_1…)
//!   are not read, so their targets are not applied (the loader warns).
//! - Skins (§3.7.3): joint matrix `Jⱼ = G(joints[j]) · IBMⱼ`, with `G` the joint node's global
//!   transform and `IBMⱼ` the inverse bind matrix (identity without `inverseBindMatrices`); a
//!   vertex's matrix is `Σₖ WEIGHTS_n[k] · J[JOINTS_n[k]]` over every set n, and "the transform
//!   of the skinned mesh node MUST be ignored". Normals go through the inverse transpose of that
//!   matrix, tangents through its upper 3×3 (both renormalised by the loader).
//! - Weights (§3.7.3.3) MUST NOT be negative and SHOULD sum to 1 (normalized integers MUST sum to
//!   255 or 65535): a vertex whose weights sum to anything else is renormalised and counted; a
//!   negative weight, or a sum of zero (no joint to follow), is an error naming the accessor.
//!
//! The accessors' types are checked in `precheck` (JOINTS_n VEC4 UNSIGNED_BYTE/SHORT, WEIGHTS_n
//! VEC4 FLOAT or normalized UNSIGNED_BYTE/SHORT, targets VEC3 of the types §3.7.2.2 and
//! `KHR_mesh_quantization` allow, inverse bind matrices MAT4 FLOAT with one per joint); their
//! bytes are read by `accessor`.

use super::accessor::{self, Buffers};
use super::SceneError;
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// A deviation of a vertex's joint weight sum from 1 beyond which it is reported (the renormalised
/// pose is used either way). The Khronos validator allows 2e-7 per non-zero weight; quantised
/// weights that meet the spec's integer sums decode within float rounding of 1.
pub const WEIGHT_SUM_TOLERANCE: f32 = 1e-3;

/// The morph weights of a mesh instance: `node.weights`, else `mesh.weights`, else none (the
/// base mesh). Their number equals the mesh's targets (checked in `precheck`).
#[must_use]
pub fn morph_weights(node: &gltf::Node<'_>, mesh: &gltf::Mesh<'_>) -> Vec<f32> {
    node.weights()
        .or_else(|| mesh.weights())
        .map(<[f32]>::to_vec)
        .unwrap_or_default()
}

/// The displacements of accessor `a` (`n` elements of `components` components, checked in
/// `precheck`), element-major.
fn deltas(
    a: &gltf::Accessor<'_>,
    n: usize,
    components: &[usize],
    buffers: Buffers<'_>,
) -> Result<Vec<f32>, SceneError> {
    let flat = accessor::read_f32(a, buffers)?;
    let found = a.dimensions().multiplicity();
    if !components.contains(&found) || flat.len() != found * n {
        let want: Vec<String> = components.iter().map(|c| format!("VEC{c}")).collect();
        return Err(SceneError::new(
            buffers.file,
            &format!("/accessors/{}", a.index()),
            format!(
                "a morph target displacement must be {} with {n} elements",
                want.join(" or ")
            ),
        ));
    }
    Ok(flat)
}

/// The xyz displacements of accessor `a` (`n` elements, checked in `precheck`).
fn displacements(
    a: &gltf::Accessor<'_>,
    n: usize,
    buffers: Buffers<'_>,
) -> Result<Vec<Vec3>, SceneError> {
    Ok(deltas(a, n, &[3], buffers)?
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect())
}

/// The vertex attributes a morph target may displace, each when the primitive has it.
pub struct Morphed<'a> {
    pub positions: &'a mut [Vec3],
    pub normals: Option<&'a mut [Vec3]>,
    pub tangents: Option<&'a mut [Vec4]>,
    /// TEXCOORD_0 and TEXCOORD_1.
    pub uvs: [Option<&'a mut [Vec2]>; 2],
    /// COLOR_0, linear RGBA.
    pub colors: Option<&'a mut [Vec4]>,
}

/// Attributes of morph targets that the `gltf` crate's `MorphTarget` does not name (it knows
/// POSITION, NORMAL and TANGENT): per target, the accessors of its TEXCOORD_0, TEXCOORD_1 and
/// COLOR_0 displacements, read from the file's JSON.
pub type ExtraTargets<'a> = Vec<[Option<gltf::Accessor<'a>>; 3]>;

/// Adds `Σᵢ weights[i] · targets[i]` to the positions, normals, xyz of the tangents, UV sets 0
/// and 1 and COLOR_0 of `v` (each when present; a VEC3 colour delta leaves alpha alone), then
/// clamps the colours to [0, 1] (§3.7.2.2). Targets of zero weight are not read.
///
/// # Errors
/// A target accessor that does not read (see `accessor`).
pub fn apply_morph(
    prim: &gltf::Primitive<'_>,
    weights: &[f32],
    extra: &ExtraTargets<'_>,
    buffers: Buffers<'_>,
    v: Morphed<'_>,
) -> Result<(), SceneError> {
    let Morphed {
        positions,
        mut normals,
        mut tangents,
        mut uvs,
        mut colors,
    } = v;
    let n = positions.len();
    let mut colors_displaced = false;
    for (t, (target, &w)) in prim.morph_targets().zip(weights).enumerate() {
        if w == 0.0 {
            continue;
        }
        let [uv0, uv1, color] = extra.get(t).cloned().unwrap_or_default();
        if let Some(a) = target.positions() {
            for (p, d) in positions.iter_mut().zip(displacements(&a, n, buffers)?) {
                *p += w * d;
            }
        }
        if let (Some(a), Some(normals)) = (target.normals(), normals.as_deref_mut()) {
            for (v, d) in normals.iter_mut().zip(displacements(&a, n, buffers)?) {
                *v += w * d;
            }
        }
        if let (Some(a), Some(tangents)) = (target.tangents(), tangents.as_deref_mut()) {
            for (t, d) in tangents.iter_mut().zip(displacements(&a, n, buffers)?) {
                *t += (w * d).extend(0.0);
            }
        }
        for (a, uv) in [uv0, uv1].into_iter().zip(uvs.iter_mut()) {
            let (Some(a), Some(uv)) = (a, uv.as_deref_mut()) else {
                continue;
            };
            for (t, d) in uv
                .iter_mut()
                .zip(deltas(&a, n, &[2], buffers)?.chunks_exact(2))
            {
                *t += w * Vec2::new(d[0], d[1]);
            }
        }
        if let (Some(a), Some(colors)) = (color, colors.as_deref_mut()) {
            let k = a.dimensions().multiplicity();
            for (c, d) in colors
                .iter_mut()
                .zip(deltas(&a, n, &[3, 4], buffers)?.chunks_exact(k))
            {
                let alpha = if k == 4 { d[3] } else { 0.0 };
                *c += w * Vec4::new(d[0], d[1], d[2], alpha);
            }
            colors_displaced = true;
        }
    }
    if let (true, Some(colors)) = (colors_displaced, colors) {
        for c in colors {
            *c = c.clamp(Vec4::ZERO, Vec4::ONE);
        }
    }
    Ok(())
}

/// Joint matrices `Jⱼ = G(joints[j]) · IBMⱼ` of `skin`, with `global[node]` the nodes' global
/// transforms (None for a node in a cycle, too deep or with a non-finite transform).
///
/// # Errors
/// A joint without a usable global transform; inverse bind matrices that do not read, are not
/// finite or whose fourth row is not (0, 0, 0, 1) (§3.7.3.1 "MUST").
pub fn joint_matrices(
    skin: &gltf::Skin<'_>,
    global: &[Option<Mat4>],
    buffers: Buffers<'_>,
) -> Result<Vec<Mat4>, SceneError> {
    let p = format!("/skins/{}", skin.index());
    let err = |pointer: &str, m: String| SceneError::new(buffers.file, pointer, m);
    let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
    let ibms: Vec<Mat4> = match skin.inverse_bind_matrices() {
        None => vec![Mat4::IDENTITY; joints.len()],
        Some(a) => {
            let ap = format!("/accessors/{}", a.index());
            let flat = accessor::read_f32(&a, buffers)?;
            if a.dimensions().multiplicity() != 16 || flat.len() < 16 * joints.len() {
                return Err(err(
                    &format!("{p}/inverseBindMatrices"),
                    format!(
                        "`{ap}` must be MAT4 with at least {} elements",
                        joints.len()
                    ),
                ));
            }
            let mut ibms = Vec::with_capacity(joints.len());
            for (j, m) in flat.chunks_exact(16).take(joints.len()).enumerate() {
                let m = Mat4::from_cols_slice(m);
                if !m.is_finite() {
                    return Err(err(&ap, format!("inverse bind matrix {j} is not finite")));
                }
                if (m.row(3) - Vec4::W).abs().max_element() > 1e-5 {
                    return Err(err(
                        &ap,
                        format!(
                            "inverse bind matrix {j} has the fourth row {}, not (0, 0, 0, 1) (glTF 2.0 §3.7.3.1)",
                            m.row(3)
                        ),
                    ));
                }
                ibms.push(m);
            }
            ibms
        }
    };
    joints
        .iter()
        .zip(ibms)
        .enumerate()
        .map(|(j, (&node, ibm))| match global.get(node).copied().flatten() {
            Some(g) => Ok(g * ibm),
            None => Err(err(
                &format!("{p}/joints/{j}"),
                format!("node {node} has no finite global transform (non-finite TRS or matrix, or a node hierarchy that is cyclic or deeper than the limit)"),
            )),
        })
        .collect()
}

/// A skinned primitive's vertices whose weights did not sum to 1: how many, and the first.
#[derive(Default)]
pub struct UnnormalisedWeights {
    /// Vertices renormalised.
    pub count: usize,
    /// The first: the WEIGHTS accessor's JSON pointer, the vertex and its weight sum.
    pub first: Option<(String, usize, f32)>,
}

/// The skinning matrix of each of the `n` vertices of `prim`: `Σₖ wₖ · joints[jₖ]` over every
/// JOINTS_n/WEIGHTS_n set, the weights renormalised to sum 1 (deviations beyond
/// [`WEIGHT_SUM_TOLERANCE`] counted in `unnormalised`). `pointer` is the primitive's.
///
/// # Errors
/// No JOINTS_0/WEIGHTS_0, a JOINTS_n without its WEIGHTS_n (or the other way round), an attribute
/// of the wrong element count, a joint index outside `skin.joints`, a negative or non-finite
/// weight, or a vertex whose weights sum to zero.
pub fn vertex_matrices(
    prim: &gltf::Primitive<'_>,
    pointer: &str,
    skin_pointer: &str,
    joints: &[Mat4],
    n: usize,
    buffers: Buffers<'_>,
    unnormalised: &mut UnnormalisedWeights,
) -> Result<Vec<Mat4>, SceneError> {
    let err = |p: &str, m: String| SceneError::new(buffers.file, p, m);
    let mut sets = Vec::new();
    for set in 0.. {
        let (j, w) = (
            prim.get(&gltf::Semantic::Joints(set)),
            prim.get(&gltf::Semantic::Weights(set)),
        );
        let (j, w) = match (j, w) {
            (None, None) => break,
            (Some(j), Some(w)) => (j, w),
            (j, _) => {
                let (has, lacks) = if j.is_some() {
                    ("JOINTS", "WEIGHTS")
                } else {
                    ("WEIGHTS", "JOINTS")
                };
                return Err(err(
                    &format!("{pointer}/attributes"),
                    format!("has {has}_{set} but no {lacks}_{set}; they come in pairs (glTF 2.0 §3.7.3.3)"),
                ));
            }
        };
        let read = |a: &gltf::Accessor<'_>, what: &str| -> Result<Vec<f32>, SceneError> {
            let v = accessor::read_f32(a, buffers)?;
            if a.dimensions().multiplicity() != 4 || v.len() != 4 * n {
                return Err(err(
                    &format!("{pointer}/attributes/{what}_{set}"),
                    format!(
                        "`/accessors/{}` must be VEC4 with {n} elements, one per vertex",
                        a.index()
                    ),
                ));
            }
            Ok(v)
        };
        sets.push((read(&j, "JOINTS")?, read(&w, "WEIGHTS")?, w.index()));
    }
    if sets.is_empty() {
        return Err(err(
            &format!("{pointer}/attributes"),
            format!("has no JOINTS_0 and WEIGHTS_0, but its node is skinned by {skin_pointer} (glTF 2.0 §3.7.3.3)"),
        ));
    }
    let mut out = Vec::with_capacity(n);
    for v in 0..n {
        let mut m = Mat4::ZERO;
        let mut sum = 0.0f32;
        for (set, (js, ws, w_acc)) in sets.iter().enumerate() {
            for k in 0..4 {
                let (j, w) = (js[4 * v + k], ws[4 * v + k]);
                if !(w.is_finite() && w >= 0.0) {
                    return Err(err(
                        &format!("/accessors/{w_acc}"),
                        format!("WEIGHTS_{set} of vertex {v} has the weight {w}; joint weights must not be negative (glTF 2.0 §3.7.3.3)"),
                    ));
                }
                // JOINTS are unsigned integers (precheck), read exactly as f32.
                let Some(joint) = joints.get(j as usize) else {
                    return Err(err(
                        &format!("{pointer}/attributes/JOINTS_{set}"),
                        format!(
                            "vertex {v} names joint {j}, but {skin_pointer} has {} (glTF 2.0 §3.7.3.3)",
                            super::precheck::counted(joints.len(), "joint")
                        ),
                    ));
                };
                if w > 0.0 {
                    m += *joint * w;
                    sum += w;
                }
            }
        }
        if !(sum > 0.0 && sum.is_finite()) {
            let w_acc = sets[0].2;
            return Err(err(
                &format!("/accessors/{w_acc}"),
                format!("the joint weights of vertex {v} sum to {sum}; a skinned vertex needs a positive weight (glTF 2.0 §3.7.3.3)"),
            ));
        }
        if (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE {
            unnormalised.count += 1;
            if unnormalised.first.is_none() {
                unnormalised.first = Some((format!("/accessors/{}", sets[0].2), v, sum));
            }
        }
        out.push(m * (1.0 / sum));
    }
    Ok(out)
}

/// How a primitive instance's vertices reach world space: one matrix (a node's global
/// transform), or one per vertex (skinning).
pub enum Placement {
    Rigid(Frame),
    Skinned(Vec<Frame>),
}

/// A vertex transform with what the loader needs of it: the matrix, the normal matrix (inverse
/// transpose of its 3×3) and whether it mirrors.
#[derive(Clone, Copy)]
pub struct Frame {
    pub matrix: Mat4,
    pub normal: Mat3,
    pub mirrors: bool,
}

impl Frame {
    #[must_use]
    pub fn new(matrix: Mat4) -> Self {
        let m3 = Mat3::from_mat4(matrix);
        Self {
            matrix,
            normal: m3.inverse().transpose(),
            mirrors: m3.determinant() < 0.0,
        }
    }
}

impl Placement {
    /// The transform of vertex `v`.
    #[must_use]
    pub fn frame(&self, v: usize) -> &Frame {
        match self {
            Self::Rigid(f) => f,
            Self::Skinned(frames) => &frames[v],
        }
    }

    /// Whether triangle (a, b, c) is mirrored (glTF 2.0 §3.7.4: a negative determinant makes the
    /// winding clockwise): the node's transform, or for a skinned triangle the mean of its
    /// vertices' matrices.
    #[must_use]
    pub fn mirrors(&self, a: usize, b: usize, c: usize) -> bool {
        match self {
            Self::Rigid(f) => f.mirrors,
            Self::Skinned(frames) => {
                let sum = Mat3::from_mat4(frames[a].matrix)
                    + Mat3::from_mat4(frames[b].matrix)
                    + Mat3::from_mat4(frames[c].matrix);
                sum.determinant() < 0.0
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_of_a_mirror_and_a_scale() {
        // A mirror in x: determinant −1; the normal matrix of diag(2, 1, 1) is diag(½, 1, 1).
        let mirror = Frame::new(Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        assert!(mirror.mirrors);
        let scale = Frame::new(Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0)));
        assert!(!scale.mirrors);
        assert_eq!(scale.normal * Vec3::X, Vec3::new(0.5, 0.0, 0.0));
        let p = Placement::Skinned(vec![mirror, mirror, scale]);
        // Sum of diag(−1, 1, 1) twice and diag(2, 1, 1): diag(0, 3, 3), determinant 0: not
        // mirrored; three mirrors are.
        assert!(!p.mirrors(0, 1, 2));
        assert!(Placement::Skinned(vec![mirror; 3]).mirrors(0, 1, 2));
    }
}
