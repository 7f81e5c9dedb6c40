//! glTF 2.0 accessors read over their buffer views, with every byte checked before it is read.
//!
//! - Layout (glTF 2.0 §3.6.2): element `i` starts at `bufferView.byteOffset + accessor.byteOffset
//!   + i × stride`, stride = `bufferView.byteStride` or, when undefined, the element size
//!   (tightly packed); an accessor without a `bufferView` is zeros.
//! - Sparse accessors (§3.6.2.3): `sparse.count` strictly increasing indices (UNSIGNED_BYTE,
//!   _SHORT or _INT) and as many tightly packed values replace those elements.
//! - Component decoding (§3.11, and the table of `KHR_mesh_quantization`): FLOAT as is;
//!   non-normalized integers as their integer value; normalized BYTE `max(c/127, −1)`,
//!   UNSIGNED_BYTE `c/255`, SHORT `max(c/32767, −1)`, UNSIGNED_SHORT `c/65535`. `normalized` must
//!   not be set on FLOAT or UNSIGNED_INT.
//!
//! Which component types an attribute may use (core glTF, or the larger set of
//! `KHR_mesh_quantization`) is checked before this, in `precheck`; the dequantisation itself is
//! the node transform and `KHR_texture_transform` of the file, so nothing here depends on it.
//! Every failure is a [`SceneError`] naming `/accessors/N` (or the buffer view at fault).

use super::SceneError;
use gltf::accessor::DataType;
use std::path::Path;

/// Largest element count of an accessor without a `bufferView` (zeros, perhaps with sparse
/// substitutions): such an accessor costs no bytes in the file, so its count alone could ask for
/// any amount of memory.
pub const MAX_ZERO_FILLED_ELEMENTS: usize = 1 << 24;

/// The buffers of a document, and the file named in errors.
#[derive(Clone, Copy)]
pub struct Buffers<'a> {
    pub file: &'a Path,
    pub data: &'a [gltf::buffer::Data],
}

/// The substituted elements of a sparse accessor.
struct Sparse<'a> {
    count: usize,
    /// `count` indices of `index_size` bytes each.
    indices: &'a [u8],
    index_size: usize,
    /// `count` tightly packed elements.
    values: &'a [u8],
}

/// Where an accessor's elements lie, after every bound has been checked.
struct Layout<'a> {
    index: usize,
    component: DataType,
    normalized: bool,
    components: usize,
    /// Element size, bytes.
    elem: usize,
    stride: usize,
    count: usize,
    /// From the first element to the end of the buffer view (None: zeros).
    data: Option<&'a [u8]>,
    sparse: Option<Sparse<'a>>,
}

impl Buffers<'_> {
    fn err(&self, pointer: &str, message: impl Into<String>) -> SceneError {
        SceneError::new(self.file, pointer, message)
    }

    /// The bytes of buffer view `view`, checked against its buffer.
    fn view_bytes(
        &self,
        view: &gltf::buffer::View<'_>,
        pointer: &str,
    ) -> Result<&[u8], SceneError> {
        let buffer = self
            .data
            .get(view.buffer().index())
            .ok_or_else(|| self.err(pointer, "refers to a missing buffer"))?;
        let end = view.offset() as u64 + view.length() as u64;
        if end > buffer.len() as u64 {
            return Err(self.err(
                &format!("/bufferViews/{}", view.index()),
                format!(
                    "ends at byte {end}, past the end of its buffer ({} bytes)",
                    buffer.len()
                ),
            ));
        }
        Ok(&buffer[view.offset()..view.offset() + view.length()])
    }

    fn layout<'s>(&'s self, a: &gltf::Accessor<'_>) -> Result<Layout<'s>, SceneError> {
        let pointer = format!("/accessors/{}", a.index());
        let component = a.data_type();
        let normalized = a.normalized();
        if normalized && matches!(component, DataType::F32 | DataType::U32) {
            // glTF 2.0 §5.1.4 (accessor.normalized).
            return Err(self.err(
                &format!("{pointer}/normalized"),
                format!(
                    "must not be true for component type {}",
                    if component == DataType::F32 {
                        "FLOAT"
                    } else {
                        "UNSIGNED_INT"
                    }
                ),
            ));
        }
        let components = a.dimensions().multiplicity();
        let elem = component.size() * components;
        let count = a.count();
        let (data, stride) = match a.view() {
            Some(view) => {
                let bytes = self.view_bytes(&view, &pointer)?;
                let stride = view.stride().unwrap_or(elem);
                if stride < elem {
                    // glTF 2.0 §3.6.2.4: elements may not overlap.
                    return Err(self.err(
                        &format!("/bufferViews/{}/byteStride", view.index()),
                        format!(
                            "{stride} is smaller than the {elem}-byte elements of accessor {}",
                            a.index()
                        ),
                    ));
                }
                if count > 0 {
                    let end = a.offset() as u64
                        + (stride as u64).saturating_mul(count as u64 - 1)
                        + elem as u64;
                    if end > bytes.len() as u64 {
                        return Err(self.err(
                            &pointer,
                            format!(
                                "reads {count} elements up to byte {end}, past the end of its buffer view ({} bytes)",
                                bytes.len()
                            ),
                        ));
                    }
                }
                (Some(&bytes[a.offset().min(bytes.len())..]), stride)
            }
            None => {
                if count > MAX_ZERO_FILLED_ELEMENTS {
                    return Err(self.err(
                        &pointer,
                        format!(
                            "has no bufferView and {count} elements; at most {MAX_ZERO_FILLED_ELEMENTS} zero-initialised elements are accepted"
                        ),
                    ));
                }
                (None, elem)
            }
        };
        let sparse = match a.sparse() {
            None => None,
            Some(s) => Some(self.sparse(&s, &pointer, count, elem)?),
        };
        Ok(Layout {
            index: a.index(),
            component,
            normalized,
            components,
            elem,
            stride,
            count,
            data,
            sparse,
        })
    }

    fn sparse<'s>(
        &'s self,
        s: &gltf::accessor::sparse::Sparse<'_>,
        pointer: &str,
        count: usize,
        elem: usize,
    ) -> Result<Sparse<'s>, SceneError> {
        let n = s.count();
        if n == 0 || n > count {
            return Err(self.err(
                &format!("{pointer}/sparse/count"),
                format!("{n} is not in [1, {count}] (the accessor's count)"),
            ));
        }
        let index_size = match s.indices().index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let slice = |view: gltf::buffer::View<'_>,
                     offset: usize,
                     size: usize,
                     what: &str|
         -> Result<&'s [u8], SceneError> {
            let p = format!("{pointer}/sparse/{what}");
            let bytes = self.view_bytes(&view, &p)?;
            let end = offset as u64 + (n as u64).saturating_mul(size as u64);
            if end > bytes.len() as u64 {
                return Err(self.err(
                    &p,
                    format!(
                        "{n} {what} ({size} bytes each) from byte {offset} end at byte {end}, past the end of buffer view {} ({} bytes)",
                        view.index(),
                        bytes.len()
                    ),
                ));
            }
            Ok(&bytes[offset..end as usize])
        };
        let indices = slice(
            s.indices().view(),
            s.indices().offset(),
            index_size,
            "indices",
        )?;
        let values = slice(s.values().view(), s.values().offset(), elem, "values")?;
        let mut previous: Option<u32> = None;
        for (k, chunk) in indices.chunks_exact(index_size).enumerate() {
            let i = unsigned(chunk);
            if previous.is_some_and(|p| i <= p) || i as usize >= count {
                return Err(self.err(
                    &format!("{pointer}/sparse/indices"),
                    format!(
                        "index {k} is {i}; sparse indices must increase strictly and stay below the accessor's count {count}"
                    ),
                ));
            }
            previous = Some(i);
        }
        Ok(Sparse {
            count: n,
            indices,
            index_size,
            values,
        })
    }
}

/// A little-endian unsigned integer of 1, 2 or 4 bytes.
fn unsigned(b: &[u8]) -> u32 {
    match b.len() {
        1 => u32::from(b[0]),
        2 => u32::from(u16::from_le_bytes([b[0], b[1]])),
        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// One component as f32: FLOAT as is, integers by value, or normalized (glTF 2.0 §3.11).
#[must_use]
pub fn decode_component(component: DataType, normalized: bool, b: &[u8]) -> f32 {
    match (component, normalized) {
        (DataType::F32, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        (DataType::I8, false) => f32::from(b[0] as i8),
        (DataType::I8, true) => (f32::from(b[0] as i8) / 127.0).max(-1.0),
        (DataType::U8, false) => f32::from(b[0]),
        (DataType::U8, true) => f32::from(b[0]) / 255.0,
        (DataType::I16, false) => f32::from(i16::from_le_bytes([b[0], b[1]])),
        (DataType::I16, true) => (f32::from(i16::from_le_bytes([b[0], b[1]])) / 32767.0).max(-1.0),
        (DataType::U16, false) => f32::from(u16::from_le_bytes([b[0], b[1]])),
        (DataType::U16, true) => f32::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0,
        // Refused by `layout` when normalized; as a value it rounds above 2²⁴.
        (DataType::U32, _) => unsigned(b) as f32,
    }
}

impl Layout<'_> {
    /// Every element, each as its components decoded by `decode`, sparse substitutions applied.
    fn read<T: Copy + Default>(&self, decode: impl Fn(&[u8]) -> T) -> Vec<T> {
        let size = self.component.size();
        let mut out = vec![T::default(); self.count * self.components];
        let element = |bytes: &[u8], dst: &mut [T]| {
            for (d, b) in dst.iter_mut().zip(bytes.chunks_exact(size)) {
                *d = decode(b);
            }
        };
        if let Some(data) = self.data {
            for (i, dst) in out.chunks_exact_mut(self.components).enumerate() {
                let start = i * self.stride;
                element(&data[start..start + self.elem], dst);
            }
        }
        if let Some(s) = &self.sparse {
            for k in 0..s.count {
                let i = unsigned(&s.indices[k * s.index_size..(k + 1) * s.index_size]) as usize;
                let dst = &mut out[i * self.components..(i + 1) * self.components];
                element(&s.values[k * self.elem..(k + 1) * self.elem], dst);
            }
        }
        out
    }
}

/// Checks every bound of accessor `a` (views, stride, count, sparse) without decoding it.
///
/// # Errors
/// The first element, index or value that lies outside its buffer view or buffer.
pub fn check(a: &gltf::Accessor<'_>, buffers: Buffers<'_>) -> Result<(), SceneError> {
    buffers.layout(a).map(|_| ())
}

/// The components of every element of `a` as f32 (`count × components` values, element-major).
///
/// # Errors
/// As [`check`], and `normalized` on FLOAT or UNSIGNED_INT.
pub fn read_f32(a: &gltf::Accessor<'_>, buffers: Buffers<'_>) -> Result<Vec<f32>, SceneError> {
    let layout = buffers.layout(a)?;
    let (component, normalized) = (layout.component, layout.normalized);
    Ok(layout.read(|b| decode_component(component, normalized, b)))
}

/// The values of a SCALAR accessor of unsigned integers (vertex indices), exactly.
///
/// # Errors
/// As [`check`], and any other type.
pub fn read_u32(a: &gltf::Accessor<'_>, buffers: Buffers<'_>) -> Result<Vec<u32>, SceneError> {
    let layout = buffers.layout(a)?;
    if layout.components != 1
        || layout.normalized
        || !matches!(
            layout.component,
            DataType::U8 | DataType::U16 | DataType::U32
        )
    {
        return Err(buffers.err(
            &format!("/accessors/{}", layout.index),
            "must be SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, not normalized",
        ));
    }
    Ok(layout.read(unsigned))
}

/// Why vertex attribute `a` breaks glTF 2.0 §3.6.2.4's rule that each element starts on a 4-byte
/// boundary of its buffer view (a BYTE VEC3 normal needs a byteStride of 4), or None. The data is
/// still read as the file lays it out.
#[must_use]
pub fn vertex_misalignment(a: &gltf::Accessor<'_>) -> Option<String> {
    let view = a.view()?;
    let elem = a.size();
    let stride = view.stride().unwrap_or(elem);
    if a.offset() % 4 != 0 {
        Some(format!("byteOffset {} is not a multiple of 4", a.offset()))
    } else if a.count() > 1 && stride % 4 != 0 {
        Some(match view.stride() {
            Some(s) => format!("byteStride {s} of buffer view {} is not a multiple of 4", view.index()),
            None => format!(
                "its {elem}-byte elements are tightly packed (buffer view {} has no byteStride; {} expected)",
                view.index(),
                elem.next_multiple_of(4)
            ),
        })
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalized_integers_follow_the_gltf_table() {
        // glTF 2.0 §3.11 and the KHR_mesh_quantization "Decoding" table: f = max(c/127, −1),
        // c/255, max(c/32767, −1), c/65535.
        let d = |t, n, b: &[u8]| decode_component(t, n, b);
        assert_eq!(d(DataType::I8, true, &[127]), 1.0);
        assert_eq!(d(DataType::I8, true, &[0x81]), -1.0); // −127
        assert_eq!(d(DataType::I8, true, &[0x80]), -1.0); // −128 clamps
        assert_eq!(d(DataType::I8, true, &[64]), 64.0 / 127.0);
        assert_eq!(d(DataType::U8, true, &[255]), 1.0);
        assert_eq!(d(DataType::U8, true, &[51]), 0.2);
        assert_eq!(d(DataType::I16, true, &32767i16.to_le_bytes()), 1.0);
        assert_eq!(d(DataType::I16, true, &(-32768i16).to_le_bytes()), -1.0);
        assert_eq!(
            d(DataType::I16, true, &(-16384i16).to_le_bytes()),
            -16384.0 / 32767.0
        );
        assert_eq!(d(DataType::U16, true, &65535u16.to_le_bytes()), 1.0);
        assert_eq!(d(DataType::U16, true, &13107u16.to_le_bytes()), 0.2);
        // Not normalized: the integer value.
        assert_eq!(d(DataType::I8, false, &[0x80]), -128.0);
        assert_eq!(d(DataType::U8, false, &[200]), 200.0);
        assert_eq!(d(DataType::I16, false, &(-300i16).to_le_bytes()), -300.0);
        assert_eq!(d(DataType::U16, false, &65535u16.to_le_bytes()), 65535.0);
        assert_eq!(d(DataType::F32, false, &1.5f32.to_le_bytes()), 1.5);
    }
}
