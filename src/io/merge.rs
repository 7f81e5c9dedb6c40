//! Merging the parts of a split render (`unweave render --sample-range START..END`) into the
//! image one render of all their samples gives.
//!
//! # What is merged, and how exactly
//! Each part's pixel is the mean of its samples, `mean_i = Σ_{s ∈ part i} f(s) / spp_i` (the
//! film counts rejected NaN/negative samples in `spp_i` with weight zero, see `integrator`), and
//! the sampler draws every random number from (seed, pixel, sample index, dimension), so the
//! sample values of disjoint ranges are exactly those of the single render. The merged pixel is
//!
//! ```text
//! merged = Σ_i mean_i · spp_i / Σ_i spp_i        (evaluated in f64, stored as f32)
//! ```
//!
//! which is the single render's mean up to float rounding: each `mean_i` was rounded to f32
//! (relative error ≤ 2⁻²⁴) and, in spectral mode, converted from XYZ to working RGB by an f32
//! 3×3 matrix before it was stored, so a merged value differs from the single render's by a few
//! f32 ulps of the pixel's largest channel (tests/merge.rs measures it on real renders: the
//! maximum difference is below 1e-6 of the pixel's largest channel; half-float parts round to
//! 2⁻¹¹ instead). Bitwise identity would need the unrounded f64 sums in each part.
//!
//! Layers:
//! - the main layer, `albedo` and any unknown layer: the spp-weighted mean above (`albedo` is a
//!   per-sample mean too, so it merges as exactly as the radiance);
//! - `normal`: the spp-weighted mean of the parts' unit normals, renormalised. The single render
//!   normalises the raw sum of its samples' normals, which a part does not store, so merged
//!   normals agree with it only approximately (to about the spread of the normals in a pixel);
//! - `depth` and `material_id`: first-sample quantities, taken from the part whose range starts
//!   lowest (sample 0 for a complete split), i.e. exactly those of the single render.
//!
//! # What is checked
//! Every part must carry `unweave:spp` and `unweave:sampleStart`; all must agree on the size,
//! the layers and channels, `chromaticities`, `whiteLuminance` and the render's identity
//! attributes ([`IDENTITY_ATTRIBUTES`]: seed, mode, working space, observer, max depth, version,
//! and `unweave:settingsHash` — a hash of the scene bytes and every setting that affects pixels
//! except the sample range). When the parts carry `unweave:settingsHash`, it stands for the scene
//! and `unweave:scene` (the path as given on the command line, which may differ between
//! machines) is not compared; without it, the scene path must be equal. The sample ranges
//! `[sampleStart, sampleStart + spp)` must be pairwise disjoint. A refusal names the two files
//! and the attribute that differs. Ranges that leave gaps are merged (the result is an unbiased
//! estimate with the summed spp) and reported as a warning, since the result is then not what
//! a single render of `min..max` gives.

use std::path::{Path, PathBuf};

use super::exr::{AttributeValue, ExrImage, ExrLayer};
use super::IoError;

/// Samples per pixel of a part (I32).
pub const ATTR_SPP: &str = "unweave:spp";
/// First sample index of a part (I32).
pub const ATTR_SAMPLE_START: &str = "unweave:sampleStart";
/// Hash of the scene bytes and every pixel-affecting setting except the sample range (text).
pub const ATTR_SETTINGS_HASH: &str = "unweave:settingsHash";
/// The scene as named on the command line (text).
pub const ATTR_SCENE: &str = "unweave:scene";
/// The sample ranges a merged file was made from, e.g. `0..4,4..8` (text, written by merge).
pub const ATTR_SAMPLE_RANGES: &str = "unweave:sampleRanges";

/// Attributes that identify one render: parts that differ in any of them are refused.
pub const IDENTITY_ATTRIBUTES: &[&str] = &[
    "unweave:seed",
    "unweave:mode",
    "unweave:workingSpace",
    "unweave:observer",
    "unweave:maxDepth",
    "unweave:version",
    ATTR_SETTINGS_HASH,
];

/// Why parts cannot be merged; names the files concerned.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// Reading a part or writing the result failed.
    #[error(transparent)]
    Io(#[from] IoError),
    /// No parts were given.
    #[error("nothing to merge: give at least one part")]
    NoParts,
    /// A part lacks an attribute merge needs, or it has the wrong type or value.
    #[error("{}: {message}", path.display())]
    BadPart {
        /// The part.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// Two parts are not of the same render.
    #[error(
        "{} and {} differ in {what} ({first_value} vs {second_value}): parts of one render must share scene, settings and seed",
        first.display(),
        second.display()
    )]
    Mismatch {
        /// One part.
        first: PathBuf,
        /// The other part.
        second: PathBuf,
        /// The differing attribute (header attribute name, or `resolution`, `layers`, …).
        what: String,
        /// Its value in `first`.
        first_value: String,
        /// Its value in `second`.
        second_value: String,
    },
    /// Two parts rendered some of the same sample indices.
    #[error(
        "{} (samples {}..{}) and {} (samples {}..{}) overlap: the sample ranges of merged parts must be disjoint",
        first.display(), first_range.0, first_range.1,
        second.display(), second_range.0, second_range.1
    )]
    Overlap {
        /// One part.
        first: PathBuf,
        /// Its sample range.
        first_range: (u64, u64),
        /// The other part.
        second: PathBuf,
        /// Its sample range.
        second_range: (u64, u64),
    },
}

/// A merged image with what it was made from.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The merged image (header: summed spp, lowest sampleStart, `unweave:sampleRanges`).
    pub image: ExrImage,
    /// The parts' sample ranges `[start, end)`, sorted.
    pub ranges: Vec<(u64, u64)>,
    /// Non-fatal findings (gaps between ranges).
    pub warnings: Vec<String>,
}

fn describe(value: Option<&AttributeValue>) -> String {
    match value {
        None => "absent".to_owned(),
        Some(AttributeValue::Text(t)) => format!("{t:?}"),
        Some(AttributeValue::I32(v)) => v.to_string(),
        Some(AttributeValue::F32(v)) => v.to_string(),
        Some(AttributeValue::F64(v)) => v.to_string(),
    }
}

fn range_of(path: &Path, image: &ExrImage) -> Result<(u64, u64), MergeError> {
    let int = |name: &str| match image.attribute(name) {
        Some(AttributeValue::I32(v)) if *v >= 0 => Ok(*v as u64),
        Some(other) => Err(MergeError::BadPart {
            path: path.to_path_buf(),
            message: format!(
                "{name} is {}; expected a non-negative integer",
                describe(Some(other))
            ),
        }),
        None => Err(MergeError::BadPart {
            path: path.to_path_buf(),
            message: format!("no {name} attribute: not a part written by `unweave render`"),
        }),
    };
    let spp = int(ATTR_SPP)?;
    let start = int(ATTR_SAMPLE_START)?;
    if spp == 0 {
        return Err(MergeError::BadPart {
            path: path.to_path_buf(),
            message: format!("{ATTR_SPP} is 0: the part holds no samples"),
        });
    }
    Ok((start, start + spp))
}

fn layout(image: &ExrImage) -> String {
    image
        .layers
        .iter()
        .map(|l| {
            let mut names: Vec<&str> = l.channels.iter().map(|(n, _)| n.as_str()).collect();
            names.sort_unstable();
            format!("{}({})", l.name, names.join(","))
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn check_same_render(
    (pa, a): (&Path, &ExrImage),
    (pb, b): (&Path, &ExrImage),
) -> Result<(), MergeError> {
    let mismatch = |what: &str, first_value: String, second_value: String| MergeError::Mismatch {
        first: pa.to_path_buf(),
        second: pb.to_path_buf(),
        what: what.to_owned(),
        first_value,
        second_value,
    };
    if (a.width, a.height) != (b.width, b.height) {
        return Err(mismatch(
            "resolution",
            format!("{}x{}", a.width, a.height),
            format!("{}x{}", b.width, b.height),
        ));
    }
    let mut names: Vec<&str> = IDENTITY_ATTRIBUTES.to_vec();
    let hashed =
        a.attribute(ATTR_SETTINGS_HASH).is_some() && b.attribute(ATTR_SETTINGS_HASH).is_some();
    if !hashed {
        names.push(ATTR_SCENE);
    }
    for name in names {
        let (va, vb) = (a.attribute(name), b.attribute(name));
        if va != vb {
            return Err(mismatch(name, describe(va), describe(vb)));
        }
    }
    if a.chromaticities != b.chromaticities {
        return Err(mismatch(
            "chromaticities",
            format!("{:?}", a.chromaticities),
            format!("{:?}", b.chromaticities),
        ));
    }
    if a.white_luminance != b.white_luminance {
        return Err(mismatch(
            "whiteLuminance",
            format!("{:?}", a.white_luminance),
            format!("{:?}", b.white_luminance),
        ));
    }
    let (la, lb) = (layout(a), layout(b));
    if la != lb {
        return Err(mismatch("layers", la, lb));
    }
    Ok(())
}

/// Merges parts of one split render (see the module docs for the checks and the rounding).
///
/// `parts` are `(file, image)` pairs as read by [`super::read_exr`]; the file names are used in
/// errors only.
///
/// # Errors
/// [`MergeError::NoParts`]; [`MergeError::BadPart`] if a part lacks `unweave:spp` /
/// `unweave:sampleStart`; [`MergeError::Mismatch`] naming two files and the attribute (or
/// `resolution`, `layers`, `chromaticities`) they differ in; [`MergeError::Overlap`] if two
/// sample ranges intersect, or the summed spp exceeds the header's 32-bit integer.
pub fn merge_parts(parts: &[(PathBuf, ExrImage)]) -> Result<Merged, MergeError> {
    if parts.is_empty() {
        return Err(MergeError::NoParts);
    }
    let mut indexed: Vec<(usize, (u64, u64))> = Vec::with_capacity(parts.len());
    for (i, (path, image)) in parts.iter().enumerate() {
        indexed.push((i, range_of(path, image)?));
        // A render never writes one: the part is damaged, and the merge would carry it on.
        for layer in &image.layers {
            for (name, data) in &layer.channels {
                if let Some(k) = data.iter().position(|v| !v.is_finite()) {
                    let full = if layer.name.is_empty() {
                        name.clone()
                    } else {
                        format!("{}.{name}", layer.name)
                    };
                    return Err(MergeError::BadPart {
                        path: path.clone(),
                        message: format!(
                            "channel {full:?} has a non-finite sample ({}) at pixel ({}, {}); a render writes none, so the part is damaged",
                            data[k],
                            k % image.width.max(1),
                            k / image.width.max(1)
                        ),
                    });
                }
            }
        }
    }
    let (p0, i0) = (&parts[0].0, &parts[0].1);
    for (path, image) in &parts[1..] {
        check_same_render((p0, i0), (path, image))?;
    }
    indexed.sort_by_key(|&(i, r)| (r, i));
    for pair in indexed.windows(2) {
        let ((ia, ra), (ib, rb)) = (pair[0], pair[1]);
        if rb.0 < ra.1 {
            return Err(MergeError::Overlap {
                first: parts[ia].0.clone(),
                first_range: ra,
                second: parts[ib].0.clone(),
                second_range: rb,
            });
        }
    }
    let mut warnings = Vec::new();
    for pair in indexed.windows(2) {
        let (ra, rb) = (pair[0].1, pair[1].1);
        if rb.0 > ra.1 {
            warnings.push(format!(
                "samples {}..{} are in no part: the merged image is an unbiased estimate, not the single render of {}..{}",
                ra.1,
                rb.0,
                indexed[0].1 .0,
                indexed[indexed.len() - 1].1 .1
            ));
        }
    }
    let total_spp: u64 = indexed.iter().map(|(_, r)| r.1 - r.0).sum();
    if total_spp > i32::MAX as u64 {
        return Err(MergeError::BadPart {
            path: parts[indexed[0].0].0.clone(),
            message: format!(
                "the parts hold {total_spp} spp in all, more than the header's limit of {}",
                i32::MAX
            ),
        });
    }
    let first_index = indexed[0].0;
    let first_image = &parts[first_index].1;
    let weights: Vec<(usize, f64)> = indexed
        .iter()
        .map(|&(i, r)| (i, (r.1 - r.0) as f64 / total_spp as f64))
        .collect();
    let n = first_image.width * first_image.height;

    let weighted_mean = |layer: &str, channel: &str| -> Vec<f64> {
        let mut acc = vec![0.0f64; n];
        for &(i, w) in &weights {
            let data = parts[i]
                .1
                .layer(layer)
                .and_then(|l| l.channel(channel))
                .expect("layouts checked equal");
            for (a, &v) in acc.iter_mut().zip(data) {
                *a += f64::from(v) * w;
            }
        }
        acc
    };

    let mut layers = Vec::with_capacity(first_image.layers.len());
    for layer in &first_image.layers {
        let channels: Vec<(String, Vec<f32>)> = match layer.name.as_str() {
            "depth" | "material_id" => layer.channels.clone(),
            "normal" if layer.channels.len() == 3 => {
                let names: Vec<&str> = layer.channels.iter().map(|(c, _)| c.as_str()).collect();
                let means: Vec<Vec<f64>> =
                    names.iter().map(|c| weighted_mean("normal", c)).collect();
                let mut out: Vec<Vec<f32>> = (0..3).map(|_| Vec::with_capacity(n)).collect();
                for ((x, y), z) in means[0].iter().zip(&means[1]).zip(&means[2]) {
                    let v = [*x, *y, *z];
                    let len = (x * x + y * y + z * z).sqrt();
                    for (k, o) in out.iter_mut().enumerate() {
                        o.push(if len > 0.0 { (v[k] / len) as f32 } else { 0.0 });
                    }
                }
                names.iter().map(|c| (*c).to_owned()).zip(out).collect()
            }
            _ => layer
                .channels
                .iter()
                .map(|(c, _)| {
                    let mean = weighted_mean(&layer.name, c);
                    (c.clone(), mean.into_iter().map(|v| v as f32).collect())
                })
                .collect(),
        };
        layers.push(ExrLayer::new(layer.name.clone(), channels));
    }

    let mut attributes = first_image.attributes.clone();
    let set = |attributes: &mut Vec<(String, AttributeValue)>, name: &str, value| match attributes
        .iter_mut()
        .find(|(n, _)| n == name)
    {
        Some(slot) => slot.1 = value,
        None => attributes.push((name.to_owned(), value)),
    };
    set(
        &mut attributes,
        ATTR_SPP,
        AttributeValue::I32(total_spp as i32),
    );
    set(
        &mut attributes,
        ATTR_SAMPLE_START,
        AttributeValue::I32(indexed[0].1 .0 as i32),
    );
    let ranges: Vec<(u64, u64)> = indexed.iter().map(|(_, r)| *r).collect();
    set(
        &mut attributes,
        ATTR_SAMPLE_RANGES,
        AttributeValue::Text(
            ranges
                .iter()
                .map(|(a, b)| format!("{a}..{b}"))
                .collect::<Vec<_>>()
                .join(","),
        ),
    );
    let sum_f64 = |name: &str| -> Option<f64> {
        parts
            .iter()
            .map(|(_, im)| match im.attribute(name) {
                Some(AttributeValue::F64(v)) => Some(*v),
                Some(AttributeValue::F32(v)) => Some(f64::from(*v)),
                Some(AttributeValue::I32(v)) => Some(f64::from(*v)),
                _ => None,
            })
            .sum()
    };
    if let Some(seconds) = sum_f64("unweave:renderSeconds") {
        set(
            &mut attributes,
            "unweave:renderSeconds",
            AttributeValue::F64(seconds),
        );
    }
    if let Some(invalid) = sum_f64("unweave:invalidSamples") {
        set(
            &mut attributes,
            "unweave:invalidSamples",
            AttributeValue::I32(invalid.min(f64::from(i32::MAX)) as i32),
        );
    }
    attributes.sort_by(|a, b| a.0.cmp(&b.0));

    Ok(Merged {
        image: ExrImage {
            width: first_image.width,
            height: first_image.height,
            layers,
            chromaticities: first_image.chromaticities,
            white_luminance: first_image.white_luminance,
            attributes,
            half: parts.iter().all(|(_, im)| im.half),
        },
        ranges,
        warnings,
    })
}

/// Reads the parts, merges them and writes `output` atomically (nothing is written on error).
///
/// # Errors
/// As [`merge_parts`], plus [`MergeError::Io`] if a part cannot be read or `output` written.
pub fn merge_files(parts: &[PathBuf], output: &Path) -> Result<Merged, MergeError> {
    let mut images = Vec::with_capacity(parts.len());
    for path in parts {
        let image = super::read_exr(path)?;
        // A render's data window starts at (0, 0); one elsewhere (a crop) is no part of one,
        // and its pixels would be merged with others they do not lie over.
        if let Ok(meta) = exr::meta::MetaData::read_from_file(path, false) {
            if let Some(h) = meta
                .headers
                .iter()
                .find(|h| h.own_attributes.layer_position != exr::math::Vec2(0, 0))
            {
                let exr::math::Vec2(x, y) = h.own_attributes.layer_position;
                return Err(MergeError::BadPart {
                    path: path.clone(),
                    message: format!(
                        "its data window starts at ({x}, {y}); the parts of a render start at (0, 0)"
                    ),
                });
            }
        }
        images.push((path.clone(), image));
    }
    let merged = merge_parts(&images)?;
    super::write_exr(output, &merged.image)?;
    Ok(merged)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2×1 part whose main layer holds per-pixel means `r`, with spp and start.
    fn part(start: i32, spp: i32, r: [f32; 2], seed: &str) -> ExrImage {
        let ch = |name: &str, v: [f32; 2]| (name.to_owned(), v.to_vec());
        ExrImage {
            width: 2,
            height: 1,
            layers: vec![
                ExrLayer::new("", vec![ch("R", r), ch("G", r), ch("B", r)]),
                ExrLayer::new("depth", vec![ch("Z", [start as f32, 1.0])]),
                ExrLayer::new(
                    "normal",
                    vec![
                        ch("X", [1.0, 0.0]),
                        ch("Y", [0.0, 1.0]),
                        ch("Z", [0.0, 0.0]),
                    ],
                ),
            ],
            chromaticities: None,
            white_luminance: Some(1.0),
            attributes: vec![
                (ATTR_SPP.into(), AttributeValue::I32(spp)),
                (ATTR_SAMPLE_START.into(), AttributeValue::I32(start)),
                ("unweave:seed".into(), AttributeValue::Text(seed.into())),
                (ATTR_SCENE.into(), AttributeValue::Text("a.gltf".into())),
            ],
            half: false,
        }
    }

    #[test]
    fn weights_by_spp_and_takes_first_sample_layers_from_the_lowest_range() {
        // Samples 0..1 had mean 1, samples 1..4 had mean 3 → (1·1 + 3·3)/4 = 2.5.
        let parts = vec![
            (PathBuf::from("b.exr"), part(1, 3, [3.0, 0.0], "7")),
            (PathBuf::from("a.exr"), part(0, 1, [1.0, 8.0], "7")),
        ];
        let merged = merge_parts(&parts).unwrap();
        let main = merged.image.layer("").unwrap();
        assert_eq!(main.channel("R").unwrap(), &[2.5, 2.0]);
        assert_eq!(
            merged.image.layer("depth").unwrap().channel("Z").unwrap()[0],
            0.0
        );
        assert_eq!(
            merged.image.attribute(ATTR_SPP),
            Some(&AttributeValue::I32(4))
        );
        assert_eq!(
            merged.image.attribute(ATTR_SAMPLE_RANGES),
            Some(&AttributeValue::Text("0..1,1..4".into()))
        );
        assert!(merged.warnings.is_empty());
    }

    #[test]
    fn refuses_overlap_naming_both_files() {
        let parts = vec![
            (PathBuf::from("a.exr"), part(0, 4, [1.0, 1.0], "7")),
            (PathBuf::from("b.exr"), part(2, 4, [1.0, 1.0], "7")),
        ];
        let e = merge_parts(&parts).unwrap_err().to_string();
        assert!(
            e.contains("a.exr (samples 0..4)") && e.contains("b.exr (samples 2..6)"),
            "{e}"
        );
    }

    #[test]
    fn refuses_another_seed_naming_the_attribute() {
        let parts = vec![
            (PathBuf::from("a.exr"), part(0, 4, [1.0, 1.0], "7")),
            (PathBuf::from("b.exr"), part(4, 4, [1.0, 1.0], "8")),
        ];
        let e = merge_parts(&parts).unwrap_err().to_string();
        assert!(
            e.contains("a.exr and b.exr differ in unweave:seed (\"7\" vs \"8\")"),
            "{e}"
        );
    }

    #[test]
    fn settings_hash_replaces_the_scene_path() {
        let mut a = part(0, 4, [1.0, 1.0], "7");
        let mut b = part(4, 4, [1.0, 1.0], "7");
        b.attributes[3].1 = AttributeValue::Text("/other/mount/a.gltf".into());
        let e = merge_parts(&[("a.exr".into(), a.clone()), ("b.exr".into(), b.clone())])
            .unwrap_err()
            .to_string();
        assert!(e.contains("differ in unweave:scene"), "{e}");
        a.attributes.push((
            ATTR_SETTINGS_HASH.into(),
            AttributeValue::Text("ab12".into()),
        ));
        b.attributes.push((
            ATTR_SETTINGS_HASH.into(),
            AttributeValue::Text("ab12".into()),
        ));
        merge_parts(&[("a.exr".into(), a.clone()), ("b.exr".into(), b.clone())]).unwrap();
        b.attributes.last_mut().unwrap().1 = AttributeValue::Text("cd34".into());
        let e = merge_parts(&[("a.exr".into(), a), ("b.exr".into(), b)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("differ in unweave:settingsHash (\"ab12\" vs \"cd34\")"),
            "{e}"
        );
    }

    #[test]
    fn gaps_are_merged_with_a_warning_and_missing_spp_is_refused() {
        let parts = vec![
            (PathBuf::from("a.exr"), part(0, 2, [1.0, 1.0], "7")),
            (PathBuf::from("b.exr"), part(4, 2, [3.0, 3.0], "7")),
        ];
        let merged = merge_parts(&parts).unwrap();
        assert_eq!(
            merged.image.layer("").unwrap().channel("G").unwrap(),
            &[2.0, 2.0]
        );
        assert!(
            merged.warnings[0].contains("samples 2..4 are in no part"),
            "{:?}",
            merged.warnings
        );
        let mut bad = part(0, 2, [1.0, 1.0], "7");
        bad.attributes.remove(0);
        let e = merge_parts(&[("c.exr".into(), bad)])
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "c.exr: no unweave:spp attribute: not a part written by `unweave render`"
        );
    }

    #[test]
    fn refuses_another_resolution() {
        let mut b = part(4, 4, [1.0, 1.0], "7");
        b.width = 1;
        b.height = 2;
        let e = merge_parts(&[
            ("a.exr".into(), part(0, 4, [1.0, 1.0], "7")),
            ("b.exr".into(), b),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("differ in resolution (2x1 vs 1x2)"), "{e}");
    }
}
