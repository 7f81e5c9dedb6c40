//! glTF 2.0 → [`Scene`]: parsing with the `gltf` crate, with our own checks in front of every
//! read so that malformed files fail with the file and JSON path instead of a panic.

use super::accessor;
use super::camera::{Camera, Projection};
use super::images;
use super::material::{AlphaMode, Attenuation, ColorSpec, Ior, Material};
use super::spectral_ext::{self, Context};
use super::texture::TextureRef;
use super::{LoadStats, PunctualKind, PunctualLight, Scene, SceneError};
use glam::{Mat4, Vec2, Vec3, Vec4};
use std::path::Path;

/// Extensions this renderer implements; any other in `extensionsRequired` is an error.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_materials_volume",
    "KHR_materials_specular",
    DISPERSION,
    super::clearcoat_ext::NAME,
    MESH_QUANTIZATION,
    super::iridescence_ext::NAME,
    super::sheen_ext::NAME,
    super::anisotropy_ext::NAME,
    super::diffuse_transmission_ext::NAME,
    "KHR_texture_transform",
    super::images::WEBP,
    super::instancing_ext::NAME,
    super::variants_ext::NAME,
    spectral_ext::NAME,
];

/// `KHR_materials_dispersion` (Khronos): `dispersion` = 20/V_d of the transmissive volume.
const DISPERSION: &str = "KHR_materials_dispersion";

/// The IOR that `KHR_materials_dispersion`'s object `ext` (at `pointer`) makes of the material's
/// `ior` (its `KHR_materials_ior` value, taken as n_d): the extension's Abbe law for
/// `dispersion` > 0, `ior` itself for 0 (no dispersion) or for an "infinite" IOR (`ior` = 0,
/// held as 10).
fn dispersion(
    file: &Path,
    ext: &serde_json::Value,
    pointer: &str,
    ior: &Ior,
) -> Result<Ior, SceneError> {
    let o = super::ext_json::ExtObject::new(ext, pointer, file, 0)?;
    let d = o.number("dispersion", 0.0, 0.0, f64::MAX, "[0, ∞)")?;
    let n_d = match *ior {
        Ior::Constant(n) if d > 0.0 && n < 10.0 => n,
        _ => return Ok(ior.clone()),
    };
    let law = Ior::Abbe {
        n_d,
        abbe: 20.0 / d,
    };
    // The law rises towards the blue; an IOR above 10 there is no material (and would be refused
    // from KHR_materials_ior).
    let n_blue = law.at(crate::spectrum::LAMBDA_MIN_NM);
    if n_blue > 10.0 {
        return Err(o.err(
            "dispersion",
            format!(
                "{d} (V_d = {:.3}) makes the IOR {n_blue:.2} at {} nm, above 10; realistic dispersion is 0 to 1 (crown glass 0.33)",
                20.0 / d,
                crate::spectrum::LAMBDA_MIN_NM
            ),
        ));
    }
    Ok(law)
}

/// `KHR_mesh_quantization`: 8- and 16-bit integer vertex attributes (read by `accessor`; the
/// component types it allows are checked in `precheck`).
pub const MESH_QUANTIZATION: &str = "KHR_mesh_quantization";

/// Largest scene file accepted, bytes.
const MAX_FILE_BYTES: u64 = 2 << 30;
/// Deepest node hierarchy accepted.
const MAX_NODE_DEPTH: usize = 256;
/// Memory a triangle costs once loaded, with a BVH, at worst (flat-shaded: three own vertices
/// of position, normal, two UV sets and tangent, 168 B; indices, material, packed triangle and
/// BVH, about 80 B).
const BYTES_PER_TRIANGLE: u64 = 256;
/// What a triangle costs more when the file has `COLOR_0` (three own vertices' RGBA, 48 B).
const COLOR_BYTES_PER_TRIANGLE: u64 = 48;

/// Triangles of one instance of `mesh`, from its accessors' counts (nothing read).
fn mesh_triangles(mesh: &gltf::Mesh<'_>) -> u64 {
    mesh.primitives()
        .map(|p| {
            let n = p
                .indices()
                .map(|a| a.count())
                .or_else(|| p.get(&gltf::Semantic::Positions).map(|a| a.count()))
                .unwrap_or(0) as u64;
            match p.mode() {
                gltf::mesh::Mode::Triangles => n / 3,
                gltf::mesh::Mode::TriangleStrip | gltf::mesh::Mode::TriangleFan => {
                    n.saturating_sub(2)
                }
                _ => 0,
            }
        })
        .fold(0, u64::saturating_add)
}

/// Triangles that `node` and its descendants instance (depth-limited like the loader), each
/// mesh counted once per `EXT_mesh_gpu_instancing` instance.
fn count_triangles(node: &gltf::Node<'_>, depth: usize, document: &gltf::Document) -> u64 {
    if depth > MAX_NODE_DEPTH {
        return 0;
    }
    let own: u64 = node.mesh().map_or(0, |m| {
        mesh_triangles(&m).saturating_mul(super::instancing_ext::instance_count(node, document))
    });
    node.children().fold(own, |acc, c| {
        acc.saturating_add(count_triangles(&c, depth + 1, document))
    })
}

/// The memory the process can still allocate, bytes: `MemAvailable` of /proc/meminfo, or less
/// where an address-space limit leaves less (None where there is no such file).
#[must_use]
pub fn available_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    let mem_available = kib * 1024;
    Some(address_space_left_bytes().map_or(mem_available, |left| left.min(mem_available)))
}

/// What the process's address-space limit (`ulimit -v`, RLIMIT_AS) leaves for allocations: the
/// soft limit of `/proc/self/limits` less the `VmSize` of `/proc/self/status`. None without a
/// limit (or where these files are not to be read).
fn address_space_left_bytes() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft: u64 = line
        .trim_start_matches("Max address space")
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let vm_kib: u64 = status
        .lines()
        .find(|l| l.starts_with("VmSize:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(soft.saturating_sub(vm_kib * 1024))
}

pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let bytes = read_scene_bytes(path)?;
    let base_dir = path.parent().unwrap_or(Path::new("."));
    load_slice(&bytes, path, base_dir)
}

/// The index and text of the first element of `values` that is not finite.
fn first_non_finite<T: std::fmt::Display>(
    values: &[T],
    finite: impl Fn(&T) -> bool,
) -> Option<(usize, String)> {
    let i = values.iter().position(|v| !finite(v))?;
    Some((i, values[i].to_string()))
}

/// The file an external (not `data:`) URI of the glTF names, checked to be a regular file of at
/// most [`MAX_FILE_BYTES`] before the `gltf` crate reads it whole; None for a data URI.
///
/// # Errors
/// A message naming the file: missing, unreadable, a device or FIFO, or over the limit.
pub(super) fn check_external_uri(uri: &str, base_dir: &Path) -> Result<(), String> {
    if uri.starts_with("data:") {
        return Ok(());
    }
    // RFC 3986 §3.1: scheme = ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":". One letter is a
    // Windows drive (`C:/…`), which glTF does not allow either but is left to the file system.
    if let Some((scheme, _)) = uri.split_once(':') {
        let is_scheme = scheme.len() > 1
            && scheme.starts_with(|c: char| c.is_ascii_alphabetic())
            && scheme
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
        if is_scheme {
            return Err(format!(
                "`{uri}`: the URI scheme `{scheme}:` is not read; unweave reads data: URIs and paths relative to the glTF file (glTF 2.0 §2.8)"
            ));
        }
    }
    let decoded = urlencoding::decode(uri).map_or(std::borrow::Cow::Borrowed(uri), |d| d);
    let path = base_dir.join(decoded.as_ref());
    crate::io::bounded::check_bounded(&path, MAX_FILE_BYTES)
        .map(|_| ())
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))
}

/// The bytes of a scene file: a regular file of at most [`MAX_FILE_BYTES`] (a device such as
/// /dev/zero reports no size and never ends).
///
/// # Errors
/// The file cannot be read, is not a regular file, or is over the limit.
pub fn read_scene_bytes(path: &Path) -> Result<Vec<u8>, SceneError> {
    crate::io::bounded::check_bounded(path, MAX_FILE_BYTES)
        .and_then(|_| crate::io::bounded::read_bounded(path, MAX_FILE_BYTES))
        .map_err(|e| SceneError::new(path, "", format!("cannot read the scene: {e}")))
}

fn json_error_location(bytes: &[u8]) -> Option<String> {
    // For a .gltf, serde_json gives line and column; for a .glb, the JSON chunk offset.
    let json = if bytes.starts_with(b"glTF") {
        gltf::Glb::from_slice(bytes).ok()?.json.into_owned()
    } else {
        bytes.to_vec()
    };
    match serde_json::from_slice::<serde_json::Value>(&json) {
        Err(e) => Some(invalid_json_message(&e)),
        Ok(_) => None,
    }
}

/// "invalid JSON at line L, column C: what" for a serde_json syntax error (its own message
/// without the position it repeats).
fn invalid_json_message(e: &serde_json::Error) -> String {
    let text = e.to_string();
    let what = text
        .rsplit_once(" at line ")
        .map_or(text.as_str(), |(what, _)| what);
    format!(
        "invalid JSON at line {}, column {}: {what}",
        e.line(),
        e.column()
    )
}

/// For JSON that parses but does not fit the glTF schema (a string where a number belongs, a
/// matrix of 15 numbers), the JSON pointer of the value serde stopped at, and serde's message
/// with its line and column (which name a character, not a member, and in a one-line file say
/// little). `None` when the JSON itself is malformed or the position cannot be placed.
fn json_value_error_location(json: &[u8], e: &serde_json::Error) -> Option<(String, String)> {
    if e.is_syntax() || e.is_eof() || e.line() == 0 {
        return None;
    }
    let root = serde_json::from_slice::<serde_json::Value>(json).ok()?;
    if !root.is_object() {
        return Some((
            String::new(),
            "not a glTF 2.0 document: the top level must be a JSON object".to_owned(),
        ));
    }
    // serde_json counts lines from 1 and columns from 1 in bytes; the column is the last byte read.
    let line_start = if e.line() == 1 {
        0
    } else {
        json.iter()
            .enumerate()
            .filter(|(_, b)| **b == b'\n')
            .nth(e.line() - 2)?
            .0
            + 1
    };
    let offset = line_start + e.column().saturating_sub(1);
    let pointer = pointer_at_offset(json, offset)?;
    let text = e.to_string();
    let message = text
        .rfind(" at line ")
        .map_or(text.as_str(), |cut| &text[..cut]);
    Some((
        pointer,
        format!("{message} (line {}, column {})", e.line(), e.column()),
    ))
}

/// The JSON pointer (RFC 6901) of the innermost value of the well-formed JSON text `json` whose
/// bytes contain `offset`.
fn pointer_at_offset(json: &[u8], offset: usize) -> Option<String> {
    struct Scan<'a> {
        bytes: &'a [u8],
        at: usize,
        target: usize,
        found: Option<String>,
    }
    impl Scan<'_> {
        fn peek(&mut self) -> Option<u8> {
            while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.bytes.get(self.at) {
                self.at += 1;
            }
            self.bytes.get(self.at).copied()
        }
        /// Skips a string starting at `"`, returning its raw contents.
        fn string(&mut self) -> Option<&[u8]> {
            let start = self.at + 1;
            self.at = start;
            loop {
                match *self.bytes.get(self.at)? {
                    b'\\' => self.at += 2,
                    b'"' => break,
                    _ => self.at += 1,
                }
            }
            self.at += 1;
            self.bytes.get(start..self.at - 1)
        }
        /// Scans one value; values finish before the containers around them, so the first
        /// one found to contain the target is the innermost.
        fn value(&mut self, path: &mut String) -> Option<()> {
            let start = self.at;
            match self.peek()? {
                b'{' => {
                    self.at += 1;
                    loop {
                        match self.peek()? {
                            b'}' => break,
                            b',' => self.at += 1,
                            b'"' => {
                                let key = String::from_utf8_lossy(self.string()?)
                                    .replace('~', "~0")
                                    .replace('/', "~1");
                                if self.peek()? != b':' {
                                    return None;
                                }
                                self.at += 1;
                                let len = path.len();
                                path.push('/');
                                path.push_str(&key);
                                self.value(path)?;
                                path.truncate(len);
                            }
                            _ => return None,
                        }
                    }
                    self.at += 1;
                }
                b'[' => {
                    self.at += 1;
                    let mut index = 0usize;
                    loop {
                        match self.peek()? {
                            b']' => break,
                            b',' => self.at += 1,
                            _ => {
                                let len = path.len();
                                path.push_str(&format!("/{index}"));
                                self.value(path)?;
                                path.truncate(len);
                                index += 1;
                            }
                        }
                    }
                    self.at += 1;
                }
                b'"' => {
                    self.string()?;
                }
                _ => {
                    while !matches!(
                        self.bytes.get(self.at),
                        None | Some(b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r')
                    ) {
                        self.at += 1;
                    }
                }
            }
            if self.found.is_none() && (start..self.at).contains(&self.target) {
                self.found = Some(path.clone());
            }
            Some(())
        }
    }
    let mut scan = Scan {
        bytes: json,
        at: 0,
        target: offset,
        found: None,
    };
    let mut path = String::new();
    scan.value(&mut path)?;
    scan.found
}

/// `meshes[0].primitives[1].indices` → `/meshes/0/primitives/1/indices`.
/// What a validation error of the `gltf` crate means at `pointer`, with the value found there.
fn validation_message(
    root: &serde_json::Value,
    pointer: &str,
    e: &gltf::json::validation::Error,
) -> String {
    use gltf::json::validation::Error;
    let found = root
        .pointer(pointer)
        .map(|v| format!(", found {}", truncated(&v.to_string(), 80)))
        .unwrap_or_default();
    match e {
        Error::Missing if pointer.ends_with("/POSITION/min") || pointer.ends_with("/POSITION/max") => {
            "a POSITION accessor needs `min` and `max` (glTF 2.0 §3.7.2.1)".into()
        }
        Error::Missing if pointer.ends_with("/spot") => {
            "a light of type \"spot\" needs a `spot` object (KHR_lights_punctual)".into()
        }
        Error::Missing => "a required property is missing".into(),
        Error::IndexOutOfBounds => format!("not the index of an existing entry{found}"),
        Error::Invalid if pointer.contains("<invalid semantic name>") => "an attribute name that is not a glTF semantic (POSITION, NORMAL, TANGENT, TEXCOORD_n, COLOR_n, JOINTS_n, WEIGHTS_n, or an application-specific name starting with `_`; glTF 2.0 §3.7.2.1)".into(),
        Error::Invalid => format!("a value the glTF 2.0 schema does not allow here{found}"),
        Error::Unsupported => format!("not supported{found}"),
        Error::Oversize => format!("larger than the glTF 2.0 schema allows{found}"),
    }
}

/// `text` cut to at most `max` characters, with an ellipsis when cut.
fn truncated(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        Some((i, _)) => format!("{}…", &text[..i]),
        None => text.to_string(),
    }
}

/// The glTF name of a JSON key as the `gltf` crate's paths spell it: its extension fields are
/// camel-cased Rust names (`khrLightsPunctual`, `extMeshGpuInstancing`), and a file says
/// `KHR_lights_punctual`.
fn gltf_key(key: &str) -> String {
    for (prefix, vendor) in [("khr", "KHR"), ("ext", "EXT")] {
        if let Some(rest) = key.strip_prefix(prefix) {
            if rest.starts_with(|c: char| c.is_ascii_uppercase()) {
                let mut out = vendor.to_string();
                for c in rest.chars() {
                    if c.is_ascii_uppercase() {
                        out.push('_');
                        out.push(c.to_ascii_lowercase());
                    } else {
                        out.push(c);
                    }
                }
                return out;
            }
        }
    }
    key.to_string()
}

fn pointer_from_gltf_path(path: &str) -> String {
    let mut out = String::new();
    for part in path.split('.') {
        let mut rest = part;
        while let Some(open) = rest.find('[') {
            out.push('/');
            out.push_str(&gltf_key(&rest[..open]));
            let close = rest[open..].find(']').map_or(rest.len(), |c| open + c);
            out.push('/');
            out.push_str(rest[open + 1..close].trim_matches('"'));
            rest = if close < rest.len() {
                &rest[close + 1..]
            } else {
                ""
            };
        }
        if !rest.is_empty() {
            out.push('/');
            out.push_str(&gltf_key(rest));
        }
    }
    out.replace("//", "/")
}

/// `gltf::Gltf::from_slice` without two refusals of the crate that glTF 2.0 does not make:
/// - of every required extension the crate itself does not know (it lists only a few):
///   `extensionsRequired` is checked against [`SUPPORTED_EXTENSIONS`] by the loader instead;
/// - of an accessor with neither `bufferView` nor `sparse`, which §3.6.2 defines as zeros
///   ("When undefined, the accessor MUST be initialized with zeros") and `accessor` reads so.
fn parse_and_validate(bytes: &[u8]) -> Result<gltf::Gltf, gltf::Error> {
    use gltf::json::validation::{Error, Validate};
    let gltf = gltf::Gltf::from_slice_without_validation(bytes)?;
    let root = gltf.document.as_json();
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| {
        let path = path();
        let p = path.as_str();
        let required = p.starts_with("extensionsRequired");
        let zero_accessor = p.starts_with("accessors[") && p.ends_with("].bufferView");
        let allowed = match error {
            Error::Unsupported => required,
            Error::Missing => zero_accessor,
            _ => false,
        };
        if !allowed {
            errors.push((path, error));
        }
    });
    if errors.is_empty() {
        Ok(gltf)
    } else {
        Err(gltf::Error::Validation(errors))
    }
}

pub fn load_slice(bytes: &[u8], file: &Path, base_dir: &Path) -> Result<Scene, SceneError> {
    // The gltf crate panics on a few malformed inputs that its validation misses; they are
    // checked in `precheck`, and anything left is caught here rather than taking the process down.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| load_checked(bytes, file, base_dir))) {
        Ok(result) => result,
        Err(_) => Err(SceneError::new(file, "", "malformed glTF: the file's structure could not be read (internal error in the glTF parser)")),
    }
}

fn load_checked(bytes: &[u8], file: &Path, base_dir: &Path) -> Result<Scene, SceneError> {
    let err = |pointer: &str, message: String| SceneError::new(file, pointer, message);
    let (json, bytes) = if bytes.starts_with(b"glTF") {
        (
            super::precheck::glb_json(bytes, file)?,
            super::precheck::glb_known_chunks(bytes),
        )
    } else {
        super::precheck::not_glb_binary(bytes, file)?;
        (bytes, std::borrow::Cow::Borrowed(bytes))
    };
    let bytes: &[u8] = &bytes;
    // JSON that is not JSON (bad syntax, or invalid UTF-8 in a string, which the `gltf` crate's
    // parser skips inside members it ignores) is refused here, before the crate reads a document
    // the precheck has not seen.
    if json.starts_with(b"\xEF\xBB\xBF") {
        return Err(err(
            "",
            "not a valid glTF 2.0 file: the JSON starts with a UTF-8 byte-order mark, which glTF 2.0 §3.2 forbids (remove its first 3 bytes)".to_string(),
        ));
    }
    let root = serde_json::from_slice::<serde_json::Value>(json).map_err(|e| {
        err(
            "",
            format!("not a valid glTF 2.0 file: {}", invalid_json_message(&e)),
        )
    })?;
    super::precheck::check(&root, file)?;
    let unapplied_targets = super::precheck::unapplied_target_attributes(&root);
    let extra_target_indices = super::precheck::extra_target_accessors(&root);
    let gltf = match parse_and_validate(bytes) {
        Ok(g) => g,
        Err(gltf::Error::Validation(errors)) => {
            let (path, e) = &errors[0];
            let more = if errors.len() > 1 {
                format!(" (and {} more)", errors.len() - 1)
            } else {
                String::new()
            };
            let pointer = pointer_from_gltf_path(&path.to_string());
            let message = validation_message(&root, &pointer, e);
            return Err(err(&pointer, format!("invalid glTF: {message}{more}")));
        }
        Err(e) => {
            if let gltf::Error::Deserialize(de) = &e {
                if let Some((pointer, message)) = json_value_error_location(json, de) {
                    return Err(err(&pointer, message));
                }
            }
            let detail = json_error_location(bytes).unwrap_or_else(|| e.to_string());
            return Err(err("", format!("not a valid glTF 2.0 file: {detail}")));
        }
    };
    let mut warnings = Vec::new();
    let root = gltf.document.as_json();
    for (i, ext) in root.extensions_required.iter().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return Err(err(
                &format!("/extensionsRequired/{i}"),
                format!(
                    "required extension `{ext}` is not supported (supported: {})",
                    SUPPORTED_EXTENSIONS.join(", ")
                ),
            ));
        }
    }
    for ext in &root.extensions_used {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            warnings.push(format!(
                "{}: optional extension `{ext}` is not supported; its effect is ignored",
                file.display()
            ));
        }
    }
    let animations = gltf.document.animations().len();
    if animations > 0 {
        warnings.push(format!(
            "{}: /animations: {animations} animation{} not played; the static pose of the node transforms and morph weights is rendered",
            file.display(),
            if animations == 1 { " is" } else { "s are" }
        ));
    }
    if let Some(first) = unapplied_targets.first() {
        warnings.push(format!(
            "{}: {first}: morphed {} not applied (unweave applies POSITION, NORMAL, TANGENT, TEXCOORD_0, TEXCOORD_1 and COLOR_0; {} such target attribute{} in the file)",
            file.display(),
            first.rsplit('/').next().unwrap_or_default(),
            unapplied_targets.len(),
            if unapplied_targets.len() == 1 { "" } else { "s" }
        ));
    }

    // -- buffers --
    let mut blob = gltf.blob.clone();
    let mut buffers = Vec::new();
    for buffer in gltf.document.buffers() {
        let pointer = format!("/buffers/{}", buffer.index());
        if let gltf::buffer::Source::Uri(uri) = buffer.source() {
            check_external_uri(uri, base_dir).map_err(|e| err(&format!("{pointer}/uri"), e))?;
        }
        let data =
            gltf::buffer::Data::from_source_and_blob(buffer.source(), Some(base_dir), &mut blob)
                .map_err(|e| {
                    let what = match buffer.source() {
                        gltf::buffer::Source::Uri(uri) if !uri.starts_with("data:") => {
                            format!("cannot read buffer `{}`: {e}", base_dir.join(uri).display())
                        }
                        gltf::buffer::Source::Bin if bytes.starts_with(b"glTF") => {
                            format!("the GLB has no BIN chunk: {e}")
                        }
                        gltf::buffer::Source::Bin => "a buffer without `uri` is the BIN chunk of a .glb; a .gltf buffer needs a `uri` (glTF 2.0 §5.10)".to_string(),
                        _ => format!("cannot decode the buffer: {e}"),
                    };
                    err(&format!("{pointer}/uri"), what)
                })?;
        // The crate pads the BIN chunk's data to 4 bytes: a chunk 1–3 bytes short of the
        // buffer would read as zeros. Its declared length is what the file holds.
        let held = match buffer.source() {
            gltf::buffer::Source::Bin => {
                super::precheck::glb_bin_length(bytes).map_or(data.len(), |n| n.min(data.len()))
            }
            gltf::buffer::Source::Uri(_) => data.len(),
        };
        if held < buffer.length() {
            return Err(err(
                &format!("{pointer}/byteLength"),
                format!(
                    "declares {} bytes but the data has {}",
                    buffer.length(),
                    held
                ),
            ));
        }
        buffers.push(data);
    }

    for view in gltf.document.views() {
        let end = view.offset() as u64 + view.length() as u64;
        let have = buffers.get(view.buffer().index()).map_or(0, |b| b.len()) as u64;
        if end > have {
            return Err(err(
                &format!("/bufferViews/{}", view.index()),
                format!("ends at byte {end}, past the end of its buffer ({have} bytes)"),
            ));
        }
    }

    // -- textures --
    let textures = images::load_textures(&gltf.document, &buffers, file, base_dir)?;

    // -- materials --
    let mut ctx = Context {
        file,
        base_dir,
        warnings: &mut warnings,
    };
    let mut materials = Vec::new();
    let texture_count = gltf.document.textures().count();
    for m in gltf.document.materials() {
        materials.push(load_material(&m, texture_count, &mut ctx)?);
    }
    let default_material = materials.len();
    materials.push(Material::gltf_default());

    // -- lights (definitions) --
    let mut light_defs = Vec::new();
    if let Some(lights) = gltf.document.lights() {
        for l in lights {
            let raw_ext = root
                .extensions
                .as_ref()
                .and_then(|e| e.khr_lights_punctual.as_ref())
                .and_then(|k| k.lights.get(l.index()))
                .and_then(|j| j.extensions.as_ref())
                .and_then(|raw| serde_json::from_str::<serde_json::Value>(raw.get()).ok());
            let spd = match raw_ext.as_ref().and_then(|v| v.get(spectral_ext::NAME)) {
                Some(v) => ctx.light(v, l.index())?,
                None => None,
            };
            let pointer = format!("/extensions/KHR_lights_punctual/lights/{}", l.index());
            let intensity = l.intensity();
            if !intensity.is_finite() || intensity < 0.0 {
                return Err(err(
                    &format!("{pointer}/intensity"),
                    format!("{intensity} is not a non-negative number"),
                ));
            }
            if intensity > super::MAX_PHOTOMETRIC {
                return Err(err(
                    &format!("{pointer}/intensity"),
                    format!(
                        "{intensity} exceeds the limit of {:e} (cd for point and spot lights, lux for directional)",
                        super::MAX_PHOTOMETRIC
                    ),
                ));
            }
            for (i, c) in l.color().iter().enumerate() {
                // KHR_lights_punctual: color is linear RGB in [0, 1]; the intensity sets the scale.
                unit_interval(&ctx, &format!("{pointer}/color/{i}"), *c)?;
            }
            if let Some(range) = l.range() {
                if !(range.is_finite() && range > 0.0) {
                    return Err(err(
                        &format!("{pointer}/range"),
                        format!("{range} is not a positive distance"),
                    ));
                }
            }
            let kind = match l.kind() {
                gltf::khr_lights_punctual::Kind::Point => PunctualKind::Point,
                gltf::khr_lights_punctual::Kind::Directional => PunctualKind::Directional,
                gltf::khr_lights_punctual::Kind::Spot {
                    inner_cone_angle,
                    outer_cone_angle,
                } => {
                    // KHR_lights_punctual: outer in (0, π/2], inner in [0, outer). inner = outer
                    // (a hard-edged cone, as Blender exports a spot with blend 0) is accepted.
                    let valid = outer_cone_angle > 0.0
                        && outer_cone_angle <= std::f32::consts::FRAC_PI_2
                        && (0.0..=outer_cone_angle).contains(&inner_cone_angle);
                    if !valid {
                        return Err(err(
                            &format!("{pointer}/spot"),
                            format!("cone angles must satisfy 0 ≤ inner ({inner_cone_angle}) ≤ outer ({outer_cone_angle}) ≤ π/2 with outer > 0"),
                        ));
                    }
                    PunctualKind::Spot {
                        inner_cone_rad: inner_cone_angle,
                        outer_cone_rad: outer_cone_angle,
                    }
                }
            };
            light_defs.push(PunctualLight {
                name: l
                    .name()
                    .map_or_else(|| format!("light {}", l.index()), str::to_owned),
                kind,
                position: Vec3::ZERO,
                direction: Vec3::NEG_Z,
                intensity,
                color: ColorSpec {
                    rgb: Vec3::from_array(l.color()),
                    spectrum: spd,
                },
                // The extension defines `range` for point and spot lights only.
                range: l.range().filter(|_| kind != PunctualKind::Directional),
            });
        }
    }

    // -- memory estimate, before anything large is allocated --
    let roots: Vec<gltf::Node<'_>> = match gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next())
    {
        Some(s) => s.nodes().collect(),
        None => gltf.document.nodes().collect(),
    };
    let mut instanced = 0u64;
    for n in &roots {
        instanced = instanced.saturating_add(count_triangles(n, 0, &gltf.document));
    }
    let has_colors = gltf
        .document
        .meshes()
        .flat_map(|m| m.primitives())
        .any(|p| p.get(&gltf::Semantic::Colors(0)).is_some());
    let per_triangle = BYTES_PER_TRIANGLE
        + if has_colors {
            COLOR_BYTES_PER_TRIANGLE
        } else {
            0
        };
    let needed = instanced.saturating_mul(per_triangle);
    if let Some(available) = available_memory_bytes() {
        if needed > available {
            return Err(err(
                "/nodes",
                format!(
                    "the scene instances {instanced} triangles, about {:.1} GiB to render; only {:.1} GiB of memory is available",
                    needed as f64 / (1u64 << 30) as f64,
                    available as f64 / (1u64 << 30) as f64
                ),
            ));
        }
    }

    // Morph target accessors of TEXCOORD_0/1 and COLOR_0 (see `deform::ExtraTargets`).
    let accessors: Vec<gltf::Accessor<'_>> = if extra_target_indices.is_empty() {
        Vec::new()
    } else {
        gltf.document.accessors().collect()
    };
    let extra_targets = extra_target_indices
        .into_iter()
        .map(|(key, targets)| {
            let resolved = targets
                .iter()
                .map(|t| t.map(|i| i.and_then(|i| accessors.get(i).cloned())))
                .collect();
            (key, resolved)
        })
        .collect();
    let variants = match gltf.document.extension_value(super::variants_ext::NAME) {
        Some(ext) => super::variants_ext::variant_names(ext, file)?,
        None => Vec::new(),
    };
    // -- node hierarchy --
    let mut builder = Builder {
        file,
        document: &gltf.document,
        buffers: &buffers,
        default_material,
        positions: Vec::new(),
        normals: Vec::new(),
        uvs: Vec::new(),
        uvs1: Vec::new(),
        tangents: Vec::new(),
        colors: Vec::new(),
        has_colors: false,
        clamped_colors: ClampedColors::default(),
        extra_targets,
        triangles: Vec::new(),
        triangle_materials: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
        stats: LoadStats::default(),
        warnings: Vec::new(),
        missing_uv_reported: std::collections::HashSet::new(),
        misaligned_reported: std::collections::HashSet::new(),
        anisotropic: materials.iter().map(|m| m.anisotropy.is_some()).collect(),
        untangented_reported: false,
        variant_count: variants.len(),
        material_count: gltf.document.materials().len(),
        variant_mappings: Vec::new(),
        node_globals: if gltf.document.skins().len() > 0 {
            node_global_transforms(&gltf.document)
        } else {
            Vec::new()
        },
        unnormalised_weights: super::deform::UnnormalisedWeights::default(),
    };
    let scene = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next());
    match scene {
        Some(s) => {
            for node in s.nodes() {
                builder.visit(&node, Mat4::IDENTITY, 0, &light_defs)?;
            }
        }
        None => {
            // No scene: render every root node (nodes nobody lists as a child).
            let mut is_child = vec![false; gltf.document.nodes().len()];
            for n in gltf.document.nodes() {
                for c in n.children() {
                    is_child[c.index()] = true;
                }
            }
            for n in gltf.document.nodes().filter(|n| !is_child[n.index()]) {
                builder.visit(&n, Mat4::IDENTITY, 0, &light_defs)?;
            }
        }
    }
    warnings.extend(builder.warnings);
    if let Some((pointer, v, sum)) = &builder.unnormalised_weights.first {
        warnings.push(format!(
            "{}: {pointer}: the joint weights of vertex {v} sum to {sum}, not 1 (glTF 2.0 §3.7.3.3); the {} vertices whose sums deviate by more than {} were renormalised",
            file.display(),
            builder.unnormalised_weights.count,
            super::deform::WEIGHT_SUM_TOLERANCE
        ));
    }
    if let Some((pointer, v, value)) = &builder.clamped_colors.first {
        warnings.push(format!(
            "{}: {pointer}: COLOR_0 {v} is {value}, outside [0, 1]; clamped as glTF 2.0 §3.7.2.1 requires ({} component{} clamped in the file)",
            file.display(),
            builder.clamped_colors.count,
            if builder.clamped_colors.count == 1 { "" } else { "s" }
        ));
    }
    debug_assert!(builder.colors.is_empty() || builder.colors.len() == builder.positions.len());
    if builder.stats.degenerate_triangles > 0 {
        warnings.push(format!(
            "{}: skipped {} degenerate (zero-area) triangles",
            file.display(),
            builder.stats.degenerate_triangles
        ));
    }
    if builder.stats.overflowing_triangles > 0 {
        warnings.push(format!(
            "{}: skipped {} triangles whose area overflows 32-bit floats (world coordinates or node scales beyond about 1e19); scale the scene down",
            file.display(),
            builder.stats.overflowing_triangles
        ));
    }
    let mut cameras = builder.cameras;
    if cameras.is_empty() {
        let (lo, hi) = builder.positions.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let (lo, hi) = if lo.x <= hi.x {
            (lo, hi)
        } else {
            (Vec3::splat(-1.0), Vec3::splat(1.0))
        };
        cameras.push(Camera::framing(lo, hi));
    }
    Ok(Scene {
        source: file.to_path_buf(),
        positions: builder.positions,
        normals: builder.normals,
        uvs: builder.uvs,
        uvs1: builder.uvs1,
        tangents: builder.tangents,
        colors: builder.colors,
        triangles: builder.triangles,
        triangle_materials: builder.triangle_materials,
        materials,
        textures,
        lights: builder.lights,
        environment: None,
        cameras,
        warnings,
        stats: builder.stats,
        variants,
        variant_mappings: builder.variant_mappings,
    })
}

/// UV sets the renderer reads (`TEXCOORD_0`, `TEXCOORD_1`); a texture naming a higher set
/// reads the last of them (the loader warns).
const UV_SETS: u32 = 2;

fn texture_ref(info: &gltf::texture::Info<'_>) -> TextureRef {
    let mut r = TextureRef {
        texture: info.texture().index(),
        tex_coord: info.tex_coord().min(UV_SETS - 1),
        transform: TextureRef::IDENTITY,
    };
    if let Some(t) = info.texture_transform() {
        r.transform = TextureRef::transform_from(t.offset(), t.rotation(), t.scale());
        if let Some(tc) = t.tex_coord() {
            r.tex_coord = tc.min(UV_SETS - 1);
        }
    }
    r
}

/// A texture a material uses: the JSON pointer of its texture info, of the `texCoord` that
/// applies (KHR_texture_transform's overrides the info's), and the set it names.
struct UvUse {
    info: String,
    tex_coord: String,
    set: u32,
}

/// The textures of `m` that the renderer samples, with the UV set each names.
fn uv_uses(m: &gltf::Material<'_>) -> Vec<UvUse> {
    let p = format!("/materials/{}", m.index().unwrap_or(0));
    let pbr = m.pbr_metallic_roughness();
    let info_use = |info: Option<gltf::texture::Info<'_>>, path: String| {
        info.map(
            |info| match info.texture_transform().and_then(|t| t.tex_coord()) {
                Some(set) => UvUse {
                    tex_coord: format!("{path}/extensions/KHR_texture_transform/texCoord"),
                    info: path,
                    set,
                },
                None => UvUse {
                    tex_coord: format!("{path}/texCoord"),
                    info: path,
                    set: info.tex_coord(),
                },
            },
        )
    };
    let mut uses = vec![
        info_use(
            pbr.base_color_texture(),
            format!("{p}/pbrMetallicRoughness/baseColorTexture"),
        ),
        info_use(
            pbr.metallic_roughness_texture(),
            format!("{p}/pbrMetallicRoughness/metallicRoughnessTexture"),
        ),
        info_use(m.emissive_texture(), format!("{p}/emissiveTexture")),
        info_use(
            m.transmission().and_then(|t| t.transmission_texture()),
            format!("{p}/extensions/KHR_materials_transmission/transmissionTexture"),
        ),
    ];
    uses.push(m.normal_texture().map(|n| UvUse {
        info: format!("{p}/normalTexture"),
        tex_coord: format!("{p}/normalTexture/texCoord"),
        set: n.tex_coord(),
    }));
    uses.into_iter().flatten().collect()
}

fn unit_interval(ctx: &Context<'_>, pointer: &str, v: f32) -> Result<f32, SceneError> {
    if v.is_finite() && (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(SceneError::new(
            ctx.file,
            pointer,
            format!("{v} is outside [0, 1]"),
        ))
    }
}

fn load_material(
    m: &gltf::Material<'_>,
    texture_count: usize,
    ctx: &mut Context<'_>,
) -> Result<Material, SceneError> {
    let index = m.index().unwrap_or(0);
    let p = format!("/materials/{index}");
    let pbr = m.pbr_metallic_roughness();
    let mut mat = Material::gltf_default();
    mat.name = m
        .name()
        .map_or_else(|| format!("material {index}"), str::to_owned);
    let bc = pbr.base_color_factor();
    for (i, c) in bc.iter().enumerate() {
        unit_interval(
            ctx,
            &format!("{p}/pbrMetallicRoughness/baseColorFactor/{i}"),
            *c,
        )?;
    }
    mat.base_color = ColorSpec::rgb(Vec3::new(bc[0], bc[1], bc[2]));
    mat.base_alpha = bc[3];
    mat.base_color_texture = pbr.base_color_texture().map(|t| texture_ref(&t));
    mat.metallic = unit_interval(
        ctx,
        &format!("{p}/pbrMetallicRoughness/metallicFactor"),
        pbr.metallic_factor(),
    )?;
    mat.roughness = unit_interval(
        ctx,
        &format!("{p}/pbrMetallicRoughness/roughnessFactor"),
        pbr.roughness_factor(),
    )?;
    mat.metallic_roughness_texture = pbr.metallic_roughness_texture().map(|t| texture_ref(&t));
    mat.normal_texture = m.normal_texture().map(|n| {
        (
            TextureRef {
                texture: n.texture().index(),
                tex_coord: n.tex_coord().min(UV_SETS - 1),
                transform: TextureRef::IDENTITY,
            },
            n.scale(),
        )
    });
    if let Some((_, scale)) = mat.normal_texture {
        if !scale.is_finite() {
            return Err(SceneError::new(
                ctx.file,
                &format!("{p}/normalTexture/scale"),
                format!("{scale} is not a finite number"),
            ));
        }
    }
    let strength = m.emissive_strength().unwrap_or(1.0);
    if !strength.is_finite() || strength < 0.0 {
        return Err(SceneError::new(
            ctx.file,
            &format!("{p}/extensions/KHR_materials_emissive_strength/emissiveStrength"),
            format!("{strength} is not a non-negative number"),
        ));
    }
    let ef = m.emissive_factor();
    for (i, c) in ef.iter().enumerate() {
        unit_interval(ctx, &format!("{p}/emissiveFactor/{i}"), *c)?;
    }
    let peak_cd_m2 = Vec3::from_array(ef).max_element() * strength;
    if peak_cd_m2 > super::MAX_PHOTOMETRIC {
        return Err(SceneError::new(
            ctx.file,
            &format!("{p}/extensions/KHR_materials_emissive_strength/emissiveStrength"),
            format!(
                "{strength} makes the emission {peak_cd_m2:e} cd/m², beyond the limit of {:e}",
                super::MAX_PHOTOMETRIC
            ),
        ));
    }
    mat.emission = ColorSpec::rgb(Vec3::from_array(ef) * strength);
    mat.emissive_texture = m.emissive_texture().map(|t| texture_ref(&t));
    if let Some(t) = m.transmission() {
        mat.transmission = unit_interval(
            ctx,
            &format!("{p}/extensions/KHR_materials_transmission/transmissionFactor"),
            t.transmission_factor(),
        )?;
        mat.transmission_texture = t.transmission_texture().map(|t| texture_ref(&t));
    }
    if let Some(ior) = m.ior() {
        if !(ior == 0.0 || (1.0..=10.0).contains(&ior)) {
            return Err(SceneError::new(
                ctx.file,
                &format!("{p}/extensions/KHR_materials_ior/ior"),
                format!("{ior} is outside [1, 10]"),
            ));
        }
        // KHR_materials_ior: ior = 0 means "infinite" (full reflection); approximate by 10.
        mat.ior = Ior::Constant(if ior == 0.0 { 10.0 } else { ior });
    }
    if let Some(ext) = m.extension_value(DISPERSION) {
        mat.ior = dispersion(
            ctx.file,
            ext,
            &format!("{p}/extensions/{DISPERSION}"),
            &mat.ior,
        )?;
    }
    if let Some(v) = m.volume() {
        let distance = v.attenuation_distance();
        let color = v.attenuation_color();
        let vp = format!("{p}/extensions/KHR_materials_volume");
        let thickness = v.thickness_factor();
        if !(thickness.is_finite() && thickness >= 0.0) {
            return Err(SceneError::new(
                ctx.file,
                &format!("{vp}/thicknessFactor"),
                format!("{thickness} is not a non-negative number"),
            ));
        }
        if distance.is_nan() || distance <= 0.0 {
            return Err(SceneError::new(
                ctx.file,
                &format!("{vp}/attenuationDistance"),
                format!("{distance} is not a positive distance"),
            ));
        }
        for (i, c) in color.iter().enumerate() {
            unit_interval(ctx, &format!("{vp}/attenuationColor/{i}"), *c)?;
        }
        // KHR_materials_volume: "thicknessFactor 0 means the material is thin-walled".
        mat.thin_walled = thickness == 0.0;
        let absorbs = distance.is_finite() && color != [1.0, 1.0, 1.0];
        if absorbs && mat.thin_walled {
            ctx.warnings.push(format!(
                "{}: {vp}: attenuation ignored: thicknessFactor 0 makes the material thin-walled (no volume to absorb in)",
                ctx.file.display()
            ));
        } else if absorbs {
            mat.attenuation = Some(Attenuation {
                color: ColorSpec::rgb(Vec3::from_array(color)),
                distance,
            });
        }
    }
    if let Some(s) = m.specular() {
        let sp = format!("{p}/extensions/KHR_materials_specular");
        unit_interval(ctx, &format!("{sp}/specularFactor"), s.specular_factor())?;
        for (i, c) in s.specular_color_factor().iter().enumerate() {
            // KHR_materials_specular: specularColorFactor is in [0, +inf).
            if !(c.is_finite() && *c >= 0.0) {
                return Err(SceneError::new(
                    ctx.file,
                    &format!("{sp}/specularColorFactor/{i}"),
                    format!("{c} is not a non-negative number"),
                ));
            }
        }
        mat.specular_factor = s.specular_factor();
        mat.specular_color = Vec3::from_array(s.specular_color_factor());
    }
    for u in uv_uses(m) {
        if u.set >= UV_SETS {
            ctx.warnings.push(format!(
                "{}: {}: set {} is not supported (unweave reads TEXCOORD_0 and TEXCOORD_1); using TEXCOORD_{}",
                ctx.file.display(),
                u.tex_coord,
                u.set,
                UV_SETS - 1
            ));
        }
    }
    // Layers the gltf crate does not expose, each read from its raw extension JSON.
    let layer = |name: &str| {
        m.extension_value(name)
            .map(|ext| (ext, format!("{p}/extensions/{name}")))
    };
    if let Some((ext, at)) = layer(super::clearcoat_ext::NAME) {
        mat.clearcoat = super::clearcoat_ext::parse(ext, &at, ctx.file, texture_count)?;
    }
    if let Some((ext, at)) = layer(super::iridescence_ext::NAME) {
        mat.iridescence = super::iridescence_ext::parse(ext, &at, ctx.file, texture_count)?;
    }
    if let Some((ext, at)) = layer(super::sheen_ext::NAME) {
        mat.sheen = super::sheen_ext::parse(ext, &at, ctx.file, texture_count)?;
    }
    if let Some((ext, at)) = layer(super::anisotropy_ext::NAME) {
        mat.anisotropy = super::anisotropy_ext::parse(ext, &at, ctx.file, texture_count)?;
    }
    if let Some((ext, at)) = layer(super::diffuse_transmission_ext::NAME) {
        mat.diffuse_transmission =
            super::diffuse_transmission_ext::parse(ext, &at, ctx.file, texture_count)?;
    }
    mat.double_sided = m.double_sided();
    mat.alpha = match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
        gltf::material::AlphaMode::Mask => {
            let cutoff = m.alpha_cutoff().unwrap_or(0.5);
            if !(cutoff.is_finite() && cutoff >= 0.0) {
                return Err(SceneError::new(
                    ctx.file,
                    &format!("{p}/alphaCutoff"),
                    format!("{cutoff} is not a non-negative number"),
                ));
            }
            AlphaMode::Mask(cutoff)
        }
        gltf::material::AlphaMode::Blend => AlphaMode::Blend,
    };
    if let Some(ext) = m.extension_value(spectral_ext::NAME) {
        let s = ctx.material(ext, index)?;
        mat.model = spectral_ext::model(&s);
        if let Some(r) = s.reflectance {
            mat.base_color.spectrum = Some(r);
        }
        if let Some(e) = s.emission {
            if mat.emission.rgb.max_element() <= 0.0 {
                ctx.warnings.push(format!(
                    "{}: {p}: has an UNWEAVE_spectral emission but emissiveFactor is black; it sets the spectral shape only, so the material does not emit",
                    ctx.file.display()
                ));
            }
            mat.emission.spectrum = Some(e);
        }
        if let Some(ior) = s.ior {
            if matches!(mat.ior, Ior::Abbe { .. }) {
                ctx.warnings.push(format!(
                    "{}: {p}: the UNWEAVE_spectral IOR replaces the {DISPERSION} Abbe law",
                    ctx.file.display()
                ));
            }
            mat.ior = ior;
        }
        let rough_model = match mat.model {
            super::MaterialModel::Dielectric => Some("dielectric (frosted glass)"),
            super::MaterialModel::Conductor { .. } => Some("conductor (a matte metal)"),
            _ => None,
        };
        if let Some(what) = rough_model {
            if mat.roughness == 1.0 && mat.metallic_roughness_texture.is_none() {
                ctx.warnings.push(format!(
                    "{}: {p}: the UNWEAVE_spectral {what} has roughness 1, glTF's default when pbrMetallicRoughness.roughnessFactor is absent; set roughnessFactor 0 for a polished surface",
                    ctx.file.display()
                ));
            }
        }
        if mat.model != super::MaterialModel::MetalRough {
            let layers = [
                (mat.clearcoat.take().is_some(), super::clearcoat_ext::NAME),
                (
                    mat.iridescence.take().is_some(),
                    super::iridescence_ext::NAME,
                ),
                (mat.sheen.take().is_some(), super::sheen_ext::NAME),
                (mat.anisotropy.take().is_some(), super::anisotropy_ext::NAME),
                (
                    mat.diffuse_transmission.take().is_some(),
                    super::diffuse_transmission_ext::NAME,
                ),
            ];
            for (_, name) in layers.iter().filter(|(present, _)| *present) {
                ctx.warnings.push(format!(
                    "{}: {p}: {name} applies to the glTF metallic-roughness model only; ignored with the UNWEAVE_spectral model",
                    ctx.file.display()
                ));
            }
        }
    }
    Ok(mat)
}

/// COLOR_0 components clamped to [0, 1]: how many, and the first (accessor pointer, vertex,
/// value).
#[derive(Default)]
struct ClampedColors {
    count: usize,
    first: Option<(String, usize, f32)>,
}

struct Builder<'a> {
    file: &'a Path,
    document: &'a gltf::Document,
    buffers: &'a [gltf::buffer::Data],
    default_material: usize,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    uvs1: Vec<Vec2>,
    tangents: Vec<Vec4>,
    /// COLOR_0 per vertex (empty until a primitive has one; then 1 for vertices without).
    colors: Vec<Vec4>,
    /// True once a primitive with COLOR_0 was added (from then on `colors` has every vertex).
    has_colors: bool,
    /// FLOAT COLOR_0 components outside [0, 1], clamped.
    clamped_colors: ClampedColors,
    /// Per (mesh, primitive) with TEXCOORD_0/1 or COLOR_0 morph targets: their accessors.
    extra_targets: std::collections::HashMap<(usize, usize), super::deform::ExtraTargets<'a>>,
    triangles: Vec<[u32; 3]>,
    triangle_materials: Vec<u32>,
    lights: Vec<PunctualLight>,
    cameras: Vec<Camera>,
    stats: LoadStats,
    warnings: Vec<String>,
    /// Texture infos already reported as naming a UV set a primitive lacks.
    missing_uv_reported: std::collections::HashSet<String>,
    /// Accessors already reported as breaking the 4-byte vertex attribute alignment.
    misaligned_reported: std::collections::HashSet<usize>,
    /// Per material index: true when it is anisotropic (`KHR_materials_anisotropy`).
    anisotropic: Vec<bool>,
    /// True once a primitive with an anisotropic material but no tangent frame was reported.
    untangented_reported: bool,
    /// Number of `KHR_materials_variants` variants and of glTF materials (for the mappings).
    variant_count: usize,
    material_count: usize,
    /// The primitive instances with variant mappings.
    variant_mappings: Vec<super::VariantMapping>,
    /// Every node's global transform (for skin joints; empty when the file has no skins).
    node_globals: Vec<Option<Mat4>>,
    /// Skinned vertices whose joint weights were renormalised.
    unnormalised_weights: super::deform::UnnormalisedWeights,
}

impl<'a> Builder<'a> {
    fn err(&self, pointer: &str, message: impl Into<String>) -> SceneError {
        SceneError::new(self.file, pointer, message)
    }

    /// The projection of `cam`, checked against the schema (glTF 2.0 §5.13–5.15): perspective
    /// 0 < yfov < π, aspectRatio > 0, znear > 0; orthographic xmag, ymag finite and non-zero,
    /// znear ≥ 0; zfar > znear for both. znear and zfar are unused by a path tracer (see
    /// `camera.rs`) but a file breaking them is not valid glTF. A negative xmag or ymag ("SHOULD
    /// NOT" in the spec; a rasteriser would mirror the image) is taken as its absolute value with
    /// a warning.
    fn camera_projection(&mut self, cam: &gltf::Camera<'_>) -> Result<Projection, SceneError> {
        let at = |kind: &str, name: &str| format!("/cameras/{}/{kind}/{name}", cam.index());
        let check_z = |this: &Self, kind: &str, znear: f32, zfar: Option<f32>, near_ok: bool| {
            if !(near_ok && znear.is_finite()) {
                let want = if kind == "perspective" {
                    "a positive distance"
                } else {
                    "a non-negative distance"
                };
                return Err(this.err(&at(kind, "znear"), format!("must be {want}, found {znear}")));
            }
            match zfar {
                Some(zfar) if zfar.is_nan() || zfar <= znear => Err(this.err(
                    &at(kind, "zfar"),
                    format!("must be greater than znear ({znear}), found {zfar}"),
                )),
                _ => Ok(()),
            }
        };
        match cam.projection() {
            gltf::camera::Projection::Perspective(p) => {
                let yfov_rad = p.yfov();
                if !(yfov_rad > 0.0 && yfov_rad < std::f32::consts::PI) {
                    return Err(self.err(
                        &at("perspective", "yfov"),
                        format!("must be an angle in radians between 0 and π, found {yfov_rad}"),
                    ));
                }
                if let Some(aspect) = p.aspect_ratio() {
                    if !(aspect > 0.0 && aspect.is_finite()) {
                        return Err(self.err(
                            &at("perspective", "aspectRatio"),
                            format!("must be a positive number, found {aspect}"),
                        ));
                    }
                }
                check_z(self, "perspective", p.znear(), p.zfar(), p.znear() > 0.0)?;
                Ok(Projection::Perspective {
                    yfov_rad,
                    aspect_ratio: p.aspect_ratio(),
                })
            }
            gltf::camera::Projection::Orthographic(o) => {
                let mut mag = [o.xmag(), o.ymag()];
                for (v, name) in mag.iter_mut().zip(["xmag", "ymag"]) {
                    if !(v.is_finite() && *v != 0.0) {
                        return Err(self.err(
                            &at("orthographic", name),
                            format!(
                                "must be a finite, non-zero half-extent in scene units, found {v}"
                            ),
                        ));
                    }
                    if *v < 0.0 {
                        self.warnings.push(format!(
                            "{}: {}: {v} is negative (the glTF spec says it should not be); using {}",
                            self.file.display(),
                            at("orthographic", name),
                            v.abs()
                        ));
                        *v = v.abs();
                    }
                }
                check_z(
                    self,
                    "orthographic",
                    o.znear(),
                    Some(o.zfar()),
                    o.znear() >= 0.0,
                )?;
                Ok(Projection::Orthographic {
                    xmag: mag[0],
                    ymag: mag[1],
                })
            }
        }
    }

    fn visit(
        &mut self,
        node: &gltf::Node<'_>,
        parent: Mat4,
        depth: usize,
        light_defs: &[PunctualLight],
    ) -> Result<(), SceneError> {
        let pointer = format!("/nodes/{}", node.index());
        if depth > MAX_NODE_DEPTH {
            return Err(self.err(
                &pointer,
                format!("node hierarchy deeper than {MAX_NODE_DEPTH} levels, unweave's limit (cycles are refused before this)"),
            ));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        if !local.is_finite() {
            return Err(self.err(&pointer, "transform has non-finite values"));
        }
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            self.add_mesh(&mesh, node, world)?;
        } else if node.extension_value(super::instancing_ext::NAME).is_some() {
            self.warnings.push(format!(
                "{}: {pointer}/extensions/{}: the node has no mesh; the extension defines no behaviour without one, so it is ignored",
                self.file.display(),
                super::instancing_ext::NAME
            ));
        }
        if let Some(light) = node.light() {
            if let Some(def) = light_defs.get(light.index()) {
                let mut l = def.clone();
                l.position = world.transform_point3(Vec3::ZERO);
                // In f64, so that a tiny but non-zero scale still gives a direction.
                let direction = world.as_dmat4().transform_vector3(glam::DVec3::NEG_Z);
                let aimed = !matches!(l.kind, PunctualKind::Point);
                match direction.try_normalize() {
                    Some(d) => l.direction = d.as_vec3(),
                    None if aimed => {
                        return Err(SceneError::new(
                            self.file,
                            &format!("/nodes/{}", node.index()),
                            format!(
                                "the world transform of light `{}` collapses its −Z axis (a scale of 0), so the light has no direction",
                                l.name
                            ),
                        ))
                    }
                    None => {}
                }
                self.lights.push(l);
            }
        }
        if let Some(cam) = node.camera() {
            let projection = self.camera_projection(&cam)?;
            // The rigid part, in f64 so that a tiny but non-zero scale still gives a rotation.
            let (scale, rotation, translation) = world.as_dmat4().to_scale_rotation_translation();
            let (rotation, translation) = (rotation.as_quat(), translation.as_vec3());
            if !(scale.is_finite() && scale.cmpne(glam::DVec3::ZERO).all() && rotation.is_finite())
            {
                return Err(SceneError::new(
                    self.file,
                    &format!("/nodes/{}", node.index()),
                    "the camera's world transform is singular (a scale of 0): it has no orientation"
                        .to_string(),
                ));
            }
            self.cameras.push(Camera {
                name: cam
                    .name()
                    .map_or_else(|| format!("camera {}", cam.index()), str::to_owned),
                camera_to_world: Mat4::from_rotation_translation(rotation, translation),
                projection,
            });
        }
        for child in node.children() {
            self.visit(&child, world, depth + 1, light_defs)?;
        }
        Ok(())
    }

    fn buffers(&self) -> accessor::Buffers<'a> {
        accessor::Buffers {
            file: self.file,
            data: self.buffers,
        }
    }

    /// The `semantic` attribute (named `name` in errors) of `prim` as `N`-component f32
    /// vectors, decoded from whichever component type the file uses (see `accessor`).
    fn read_attribute<const N: usize>(
        &self,
        prim: &gltf::Primitive<'_>,
        semantic: gltf::Semantic,
        name: &str,
    ) -> Result<Option<Vec<[f32; N]>>, SceneError> {
        let Some(a) = prim.get(&semantic) else {
            return Ok(None);
        };
        let found = a.dimensions().multiplicity();
        if found != N {
            return Err(self.err(
                &format!("/accessors/{}", a.index()),
                format!("{name} needs {N} components per element, found {found}"),
            ));
        }
        let flat = accessor::read_f32(&a, self.buffers())?;
        Ok(Some(
            flat.chunks_exact(N)
                .map(|c| std::array::from_fn(|k| c[k]))
                .collect(),
        ))
    }

    /// COLOR_0 of `prim` as linear RGBA (VEC3: alpha 1), FLOAT values outside [0, 1] clamped
    /// (glTF 2.0 §3.7.2.1: "MUST be clamped") and counted.
    ///
    /// # Errors
    /// A type other than VEC3/VEC4 (the component types are checked in `precheck`) and
    /// non-finite values, naming the accessor.
    fn read_colors(&mut self, prim: &gltf::Primitive<'_>) -> Result<Option<Vec<Vec4>>, SceneError> {
        let Some(a) = prim.get(&gltf::Semantic::Colors(0)) else {
            return Ok(None);
        };
        let pointer = format!("/accessors/{}", a.index());
        let k = a.dimensions().multiplicity();
        if k != 3 && k != 4 {
            return Err(self.err(
                &pointer,
                format!("COLOR_0 needs 3 or 4 components per element (VEC3 or VEC4), found {k}"),
            ));
        }
        let flat = accessor::read_f32(&a, self.buffers())?;
        let mut out = Vec::with_capacity(flat.len() / k);
        for (v, c) in flat.chunks_exact(k).enumerate() {
            let mut rgba = Vec4::new(c[0], c[1], c[2], if k == 4 { c[3] } else { 1.0 });
            if !rgba.is_finite() {
                return Err(self.err(
                    &pointer,
                    format!("COLOR_0 {v} is not finite ({rgba}); expected linear RGB(A) in [0, 1]"),
                ));
            }
            for x in rgba.as_mut() {
                if !(0.0..=1.0).contains(x) {
                    self.clamped_colors.count += 1;
                    self.clamped_colors
                        .first
                        .get_or_insert_with(|| (pointer.clone(), v, *x));
                    *x = x.clamp(0.0, 1.0);
                }
            }
            out.push(rgba);
        }
        Ok(Some(out))
    }

    /// The triangles of `mesh` instanced by `node` (global transform `world`), posed by the
    /// node's morph weights and skin (see `deform`).
    fn add_mesh(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        node: &gltf::Node<'_>,
        world: Mat4,
    ) -> Result<(), SceneError> {
        let morph_weights = super::deform::morph_weights(node, mesh);
        // glTF 2.0 §3.7.3.2: a skinned mesh follows its joints; the node's transform is ignored.
        let joints = match node.skin() {
            Some(skin) => Some((
                super::deform::joint_matrices(&skin, &self.node_globals, self.buffers())?,
                format!("/skins/{}", skin.index()),
            )),
            None => None,
        };
        // EXT_mesh_gpu_instancing: the mesh is drawn once per instance, at world · Tᵢ·Rᵢ·Sᵢ, and
        // not once more by itself. Read only when there are triangles to place (a count without
        // triangles passes the memory check whatever its size).
        let instances = if mesh_triangles(mesh) > 0 {
            super::instancing_ext::transforms(node, self.document, self.buffers())?
        } else {
            None
        };
        let instance_count = instances.as_ref().map_or(1, Vec::len);
        for prim in mesh.primitives() {
            let pointer = format!("/meshes/{}/primitives/{}", mesh.index(), prim.index());
            let mode = prim.mode();
            if !matches!(
                mode,
                gltf::mesh::Mode::Triangles
                    | gltf::mesh::Mode::TriangleStrip
                    | gltf::mesh::Mode::TriangleFan
            ) {
                self.warnings.push(format!(
                    "{}: {pointer}/mode: {mode:?} primitives are not rendered (only TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN)",
                    self.file.display(),
                ));
                continue;
            }
            let buffers = self.buffers();
            for (_, a) in prim.attributes() {
                accessor::check(&a, buffers)?;
                if let Some(why) = accessor::vertex_misalignment(&a) {
                    if self.misaligned_reported.insert(a.index()) {
                        self.warnings.push(format!(
                            "{}: /accessors/{}: {why}; glTF 2.0 §3.6.2.4 puts every vertex attribute element on a 4-byte boundary (read as laid out)",
                            self.file.display(),
                            a.index()
                        ));
                    }
                }
            }
            if let Some(i) = prim.indices() {
                accessor::check(&i, buffers)?;
            }
            let pos_acc = prim.get(&gltf::Semantic::Positions).ok_or_else(|| {
                self.err(
                    &format!("{pointer}/attributes"),
                    "has no POSITION attribute",
                )
            })?;
            let mut positions: Vec<Vec3> = self
                .read_attribute::<3>(&prim, gltf::Semantic::Positions, "POSITION")?
                .unwrap_or_default()
                .into_iter()
                .map(Vec3::from_array)
                .collect();
            if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
                return Err(self.err(
                    &format!("/accessors/{}", pos_acc.index()),
                    format!("POSITION {i} is not finite ({})", positions[i]),
                ));
            }
            let n = positions.len();
            let vertex_indices: Vec<u32> = match prim.indices() {
                Some(i) => accessor::read_u32(&i, buffers)?,
                None => (0..n as u32).collect(),
            };
            let strip_or_fan = mode != gltf::mesh::Mode::Triangles;
            if strip_or_fan && vertex_indices.len() < 3 {
                self.warnings.push(format!(
                    "{}: {pointer}: {mode:?} with {} indices has no triangle",
                    self.file.display(),
                    vertex_indices.len()
                ));
            }
            let indices = triangle_list(mode, vertex_indices);
            if !strip_or_fan && indices.len() % 3 != 0 {
                self.warnings.push(format!(
                    "{}: {pointer}: {} indices is not a multiple of 3; the last {} ignored",
                    self.file.display(),
                    indices.len(),
                    indices.len() % 3
                ));
            }
            if let Some(bad) = indices.iter().find(|&&i| i as usize >= n) {
                return Err(self.err(
                    &format!("{pointer}/indices"),
                    format!("index {bad} is out of range for {n} vertices"),
                ));
            }
            let vec3s = |v: Vec<[f32; 3]>| v.into_iter().map(Vec3::from_array).collect();
            let vec2s = |v: Vec<[f32; 2]>| v.into_iter().map(Vec2::from_array).collect();
            let mut normals: Option<Vec<Vec3>> = self
                .read_attribute::<3>(&prim, gltf::Semantic::Normals, "NORMAL")?
                .map(vec3s);
            let mut uvs: Option<Vec<Vec2>> = self
                .read_attribute::<2>(&prim, gltf::Semantic::TexCoords(0), "TEXCOORD_0")?
                .map(vec2s);
            let mut uvs1: Option<Vec<Vec2>> = self
                .read_attribute::<2>(&prim, gltf::Semantic::TexCoords(1), "TEXCOORD_1")?
                .map(vec2s);
            let mut tangents: Option<Vec<Vec4>> = self
                .read_attribute::<4>(&prim, gltf::Semantic::Tangents, "TANGENT")?
                .map(|t| t.into_iter().map(Vec4::from_array).collect());
            let mut colors = self.read_colors(&prim)?;
            for (set, uv) in [(0, &uvs), (1, &uvs1)] {
                let Some(uv) = uv else { continue };
                if let Some(i) = uv.iter().position(|t| !t.is_finite()) {
                    let acc = prim
                        .get(&gltf::Semantic::TexCoords(set))
                        .map_or(0, |a| a.index());
                    return Err(self.err(
                        &format!("/accessors/{acc}"),
                        format!("TEXCOORD_{set} {i} is not finite ({})", uv[i]),
                    ));
                }
            }
            // Non-finite shading frames would turn every path that meets them into NaN.
            let bad_normal = normals
                .as_deref()
                .and_then(|v| first_non_finite(v, |n| n.is_finite()));
            let bad_tangent = tangents
                .as_deref()
                .and_then(|v| first_non_finite(v, |t| t.is_finite()));
            for (semantic, what, bad) in [
                (gltf::Semantic::Normals, "NORMAL", bad_normal),
                (gltf::Semantic::Tangents, "TANGENT", bad_tangent),
            ] {
                if let Some((i, v)) = bad {
                    let acc = prim.get(&semantic).map_or(0, |a| a.index());
                    return Err(self.err(
                        &format!("/accessors/{acc}"),
                        format!("{what} {i} is not finite ({v})"),
                    ));
                }
            }
            for (what, len) in [
                ("NORMAL", normals.as_ref().map(Vec::len)),
                ("TEXCOORD_0", uvs.as_ref().map(Vec::len)),
                ("TEXCOORD_1", uvs1.as_ref().map(Vec::len)),
                ("TANGENT", tangents.as_ref().map(Vec::len)),
                ("COLOR_0", colors.as_ref().map(Vec::len)),
            ] {
                if let Some(len) = len {
                    if len != n {
                        return Err(self.err(
                            &format!("{pointer}/attributes/{what}"),
                            format!("has {len} elements but POSITION has {n}"),
                        ));
                    }
                }
            }
            // What the vertex arrays below hold in place of a missing set: TEXCOORD_0 for a
            // missing TEXCOORD_1, (0, 0) for a missing TEXCOORD_0.
            for u in uv_uses(&prim.material()) {
                let set = u.set.min(UV_SETS - 1);
                let has = |s: u32| prim.get(&gltf::Semantic::TexCoords(s)).is_some();
                if has(set) || !self.missing_uv_reported.insert(u.info.clone()) {
                    continue;
                }
                let fallback = if set == 1 && has(0) {
                    "using TEXCOORD_0"
                } else {
                    "the texture is sampled at UV (0, 0) everywhere"
                };
                self.warnings.push(format!(
                    "{}: {pointer}: {} reads TEXCOORD_{set}, which the primitive does not have; {fallback} (reported for the first such primitive only)",
                    self.file.display(),
                    u.info,
                ));
            }
            let material = prim.material().index().unwrap_or(self.default_material) as u32;
            let variant_choices = match prim.extension_value(super::variants_ext::NAME) {
                Some(ext) => super::variants_ext::mappings(
                    ext,
                    &format!("{pointer}/extensions/{}", super::variants_ext::NAME),
                    self.file,
                    self.material_count,
                    self.variant_count,
                )?,
                None => Vec::new(),
            };
            let first_triangle = self.triangles.len() as u32;
            // Anisotropy needs a tangent: TANGENT (ignored on flat-shaded primitives, glTF 2.0
            // §3.7.2.1) or one derived from TEXCOORD_0 (see `SurfacePoint::new`).
            let has_tangent = (tangents.is_some() && normals.is_some()) || uvs.is_some();
            if !has_tangent
                && !self.untangented_reported
                && self.anisotropic.get(material as usize) == Some(&true)
            {
                self.untangented_reported = true;
                self.warnings.push(format!(
                    "{}: {pointer}: material {material} uses {} but the primitive has neither TANGENT nor TEXCOORD_0; its anisotropy follows an arbitrary tangent (reported for the first such primitive only)",
                    self.file.display(),
                    super::anisotropy_ext::NAME,
                ));
            }
            // -- pose: morph targets, then the skin or the node transform --
            if !morph_weights.is_empty() {
                let no_extra = Vec::new();
                let extra = self
                    .extra_targets
                    .get(&(mesh.index(), prim.index()))
                    .unwrap_or(&no_extra);
                super::deform::apply_morph(
                    &prim,
                    &morph_weights,
                    extra,
                    buffers,
                    super::deform::Morphed {
                        positions: &mut positions,
                        normals: normals.as_deref_mut(),
                        tangents: tangents.as_deref_mut(),
                        uvs: [uvs.as_deref_mut(), uvs1.as_deref_mut()],
                        colors: colors.as_deref_mut(),
                    },
                )?;
                for (set, uv) in [(0, &uvs), (1, &uvs1)] {
                    if let Some(i) = uv
                        .as_ref()
                        .and_then(|u| u.iter().position(|t| !t.is_finite()))
                    {
                        return Err(self.err(
                            &format!("{pointer}/targets"),
                            format!("TEXCOORD_{set} {i} is not finite once morphed"),
                        ));
                    }
                }
                if let Some(i) = colors
                    .as_ref()
                    .and_then(|c| c.iter().position(|c| !c.is_finite()))
                {
                    return Err(self.err(
                        &format!("{pointer}/targets"),
                        format!("COLOR_0 {i} is not finite once morphed"),
                    ));
                }
            }
            // Vertex colours are stored for the whole scene once any primitive has them.
            if colors.is_some() && !self.has_colors {
                self.has_colors = true;
                self.colors.resize(self.positions.len(), Vec4::ONE);
            }
            let store_colors = self.has_colors;
            let skinned = match &joints {
                Some((joints, skin_pointer)) => Some(super::deform::Placement::Skinned(
                    super::deform::vertex_matrices(
                        &prim,
                        &pointer,
                        skin_pointer,
                        joints,
                        n,
                        buffers,
                        &mut self.unnormalised_weights,
                    )?
                    .into_iter()
                    .map(super::deform::Frame::new)
                    .collect(),
                )),
                None => None,
            };
            // Once per EXT_mesh_gpu_instancing instance (skinned nodes have none, see
            // `instancing_ext`), each placed like a node of its own.
            for instance in 0..instance_count {
                let rigid;
                let placement = match &skinned {
                    Some(p) => p,
                    None => {
                        let world = match &instances {
                            Some(t) => world * t[instance],
                            None => world,
                        };
                        rigid = super::deform::Placement::Rigid(super::deform::Frame::new(world));
                        &rigid
                    }
                };
                let world_pos: Vec<Vec3> = positions
                    .iter()
                    .enumerate()
                    .map(|(v, p)| placement.frame(v).matrix.transform_point3(*p))
                    .collect();
                if let Some(v) = world_pos.iter().position(|p| !p.is_finite()) {
                    return Err(self.err(
                        &pointer,
                        format!(
                            "vertex {v}{} is not finite once posed ({}; its morph weights, joints or node transform overflow)",
                            if instances.is_some() {
                                format!(" of {} instance {instance}", super::instancing_ext::NAME)
                            } else {
                                String::new()
                            },
                            world_pos[v]
                        ),
                    ));
                }
                // Without normals, glTF says flat shading: give each triangle its own vertices.
                let flat = normals.is_none();
                let base = self.positions.len() as u32;
                if !flat {
                    let normals = normals.as_ref().expect("not flat");
                    self.positions.extend_from_slice(&world_pos);
                    for (v, nrm) in normals.iter().enumerate() {
                        // Zero or non-finite normals stay zero; the hit falls back to the face normal.
                        let w = (placement.frame(v).normal * *nrm).normalize_or_zero();
                        self.normals
                            .push(if w.is_finite() { w } else { Vec3::ZERO });
                    }
                    self.uvs
                        .extend(uvs.clone().unwrap_or_else(|| vec![Vec2::ZERO; n]));
                    self.uvs1.extend(
                        uvs1.clone()
                            .or_else(|| uvs.clone())
                            .unwrap_or_else(|| vec![Vec2::ZERO; n]),
                    );
                    match &tangents {
                        Some(t) => self.tangents.extend(t.iter().enumerate().map(|(v, t)| {
                            let frame = placement.frame(v);
                            let d = frame
                                .matrix
                                .transform_vector3(t.truncate())
                                .normalize_or_zero();
                            d.extend(if frame.mirrors { -t.w } else { t.w })
                        })),
                        None => self.tangents.extend(std::iter::repeat_n(Vec4::ZERO, n)),
                    }
                    if store_colors {
                        match &colors {
                            Some(c) => self.colors.extend_from_slice(c),
                            None => self.colors.extend(std::iter::repeat_n(Vec4::ONE, n)),
                        }
                    }
                }
                for tri in indices.chunks_exact(3) {
                    let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
                    let (pa, pb, pc) = (world_pos[a], world_pos[b], world_pos[c]);
                    let area2 = (pb - pa).cross(pc - pa).length();
                    if area2.is_infinite() {
                        self.stats.overflowing_triangles += 1;
                        continue;
                    }
                    if area2.is_nan() || area2 <= 0.0 {
                        self.stats.degenerate_triangles += 1;
                        continue;
                    }
                    let flips = placement.mirrors(a, b, c);
                    let tri_idx = if flat {
                        let ng = (pb - pa).cross(pc - pa).normalize();
                        let ng = if flips { -ng } else { ng };
                        let start = self.positions.len() as u32;
                        for &v in &[a, b, c] {
                            self.positions.push(world_pos[v]);
                            self.normals.push(ng);
                            self.uvs.push(uvs.as_ref().map_or(Vec2::ZERO, |u| u[v]));
                            self.uvs1
                                .push(uvs1.as_ref().or(uvs.as_ref()).map_or(Vec2::ZERO, |u| u[v]));
                            self.tangents.push(Vec4::ZERO);
                            if store_colors {
                                self.colors
                                    .push(colors.as_ref().map_or(Vec4::ONE, |c| c[v]));
                            }
                        }
                        [start, start + 1, start + 2]
                    } else {
                        [base + a as u32, base + b as u32, base + c as u32]
                    };
                    // Mirroring transforms flip the winding; keep counter-clockwise = front.
                    let tri_idx = if flips {
                        [tri_idx[0], tri_idx[2], tri_idx[1]]
                    } else {
                        tri_idx
                    };
                    self.triangles.push(tri_idx);
                    self.triangle_materials.push(material);
                    self.stats.triangles += 1;
                }
            }
            if !variant_choices.is_empty() {
                self.variant_mappings.push(super::VariantMapping {
                    triangles: first_triangle..self.triangles.len() as u32,
                    choices: variant_choices,
                });
            }
        }
        Ok(())
    }
}

/// The global transform of every node of `document` (the product of its ancestors' local
/// transforms), None for a node whose chain is cyclic, deeper than [`MAX_NODE_DEPTH`] or not
/// finite. (The precheck has refused a node listed as a child twice, so each has one parent.)
fn node_global_transforms(document: &gltf::Document) -> Vec<Option<Mat4>> {
    let n = document.nodes().len();
    let mut parent = vec![None; n];
    for node in document.nodes() {
        for c in node.children() {
            parent[c.index()].get_or_insert(node.index());
        }
    }
    let local: Vec<Mat4> = document
        .nodes()
        .map(|n| Mat4::from_cols_array_2d(&n.transform().matrix()))
        .collect();
    (0..n)
        .map(|i| {
            let (mut m, mut at) = (local[i], i);
            for _ in 0..=MAX_NODE_DEPTH {
                match parent[at] {
                    None => return m.is_finite().then_some(m),
                    Some(p) => {
                        m = local[p] * m;
                        at = p;
                    }
                }
            }
            None
        })
        .collect()
}

/// The triangle-list indices of a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN primitive
/// (glTF 2.0 §3.7.2.1): strip triangle i is (vᵢ, v_{i+1+i%2}, v_{i+2−i%2}), keeping every
/// triangle's winding; fan triangle i is (v_{i+1}, v_{i+2}, v₀).
fn triangle_list(mode: gltf::mesh::Mode, indices: Vec<u32>) -> Vec<u32> {
    let n = indices.len();
    match mode {
        gltf::mesh::Mode::TriangleStrip => (0..n.saturating_sub(2))
            .flat_map(|i| {
                let odd = i % 2;
                [indices[i], indices[i + 1 + odd], indices[i + 2 - odd]]
            })
            .collect(),
        gltf::mesh::Mode::TriangleFan => (0..n.saturating_sub(2))
            .flat_map(|i| [indices[i + 1], indices[i + 2], indices[0]])
            .collect(),
        _ => indices,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_become_triangle_lists() {
        use gltf::mesh::Mode;
        // glTF 2.0 §3.7.2.1, with vertices 10..15.
        let v: Vec<u32> = (10..15).collect();
        assert_eq!(
            triangle_list(Mode::TriangleStrip, v.clone()),
            [10, 11, 12, 11, 13, 12, 12, 13, 14]
        );
        assert_eq!(
            triangle_list(Mode::TriangleFan, v.clone()),
            [11, 12, 10, 12, 13, 10, 13, 14, 10]
        );
        assert_eq!(triangle_list(Mode::Triangles, v.clone()), v);
        assert!(triangle_list(Mode::TriangleStrip, vec![1, 2]).is_empty());
    }

    #[test]
    fn gltf_paths_become_json_pointers() {
        assert_eq!(
            pointer_from_gltf_path("meshes[0].primitives[1].attributes[\"POSITION\"]"),
            "/meshes/0/primitives/1/attributes/POSITION"
        );
        assert_eq!(pointer_from_gltf_path("accessors[3]"), "/accessors/3");
    }
}
