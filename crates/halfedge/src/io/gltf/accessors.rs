//! An accessor's values as `f64`, from its buffer view (tightly packed or strided), or
//! zeros without one, plus its sparse replacements, every index, offset and length
//! checked.

use super::read::structural;
use crate::io::ReadError;
use gltf::json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::validation::{Checked, USize64};
use std::borrow::Cow;

/// Accessors without a buffer view (all zeros, plus sparse values) may not claim more
/// elements than this: their size is not bounded by the file's.
const MAX_VIEWLESS_ELEMENTS: usize = 1 << 24;

/// The document and its loaded buffers, to read accessors from.
pub(super) struct Accessors<'r, 'b> {
    pub(super) root: &'r json::Root,
    pub(super) buffers: &'r [Option<Cow<'b, [u8]>>],
    /// Whether the file is GLB (structural errors are then at byte 0, else at line 0).
    pub(super) glb: bool,
}

impl Accessors<'_, '_> {
    /// A structural error (see [`structural`]).
    pub(super) fn err(&self, message: impl Into<String>) -> ReadError {
        structural(self.glb, message)
    }

    /// The bytes of a buffer view and its stride.
    fn view(&self, v: usize) -> Result<(&[u8], Option<usize>), ReadError> {
        let view = self
            .root
            .buffer_views
            .get(v)
            .ok_or_else(|| self.err(format!("buffer view {v} does not exist")))?;
        let b = view.buffer.value();
        let buffer = self
            .buffers
            .get(b)
            .and_then(|d| d.as_deref())
            .ok_or_else(|| self.err(format!("buffer view {v}: buffer {b} does not exist")))?;
        let start = view.byte_offset.map_or(0, |o| o.0);
        let len = view.byte_length.0;
        let slice = start
            .checked_add(len)
            .and_then(|end| buffer.get(usize::try_from(start).ok()?..usize::try_from(end).ok()?))
            .ok_or_else(|| {
                self.err(format!(
                    "buffer view {v} (bytes {start} + {len}) lies outside buffer {b} of {} bytes",
                    buffer.len()
                ))
            })?;
        Ok((slice, view.byte_stride.map(|s| s.0).filter(|&s| s > 0)))
    }

    /// `count` elements of `ncomp` components, tightly packed or strided, from a view.
    #[allow(clippy::too_many_arguments)]
    fn strided(
        &self,
        v: usize,
        offset: usize,
        stride: Option<usize>,
        count: usize,
        ty: ComponentType,
        ncomp: usize,
        normalized: bool,
        what: &str,
    ) -> Result<Vec<f64>, ReadError> {
        let (data, view_stride) = self.view(v)?;
        let elem = ty.size() * ncomp;
        let stride = stride.or(view_stride).unwrap_or(elem);
        if stride < elem {
            return Err(self.err(format!(
                "{what}: byte stride {stride} is smaller than an element ({elem} bytes)"
            )));
        }
        if count == 0 {
            return Ok(Vec::new());
        }
        let needed = (count - 1)
            .checked_mul(stride)
            .and_then(|n| n.checked_add(offset))
            .and_then(|n| n.checked_add(elem));
        if needed.is_none_or(|n| n > data.len()) {
            return Err(self.err(format!(
                "{what}: {count} elements from byte {offset} do not fit buffer view {v} of {} bytes",
                data.len()
            )));
        }
        // `count <= data.len() / stride + 1`: the capacity is bounded by the file.
        let mut out = Vec::with_capacity(count * ncomp);
        for i in 0..count {
            let at = offset + i * stride;
            for c in 0..ncomp {
                let x = component(data, at + c * ty.size(), ty, normalized)
                    .ok_or_else(|| self.err(format!("{what}: element {i} out of bounds")))?;
                out.push(x);
            }
        }
        Ok(out)
    }

    /// The values of accessor `a`, which must have type `want`, as `f64`, element after
    /// element; the second value is its component type.
    pub(super) fn accessor(
        &self,
        a: usize,
        want: Type,
        integer_only: bool,
        what: &str,
    ) -> Result<(Vec<f64>, ComponentType), ReadError> {
        let acc = self
            .root
            .accessors
            .get(a)
            .ok_or_else(|| self.err(format!("{what}: accessor {a} does not exist")))?;
        let what = format!("{what} (accessor {a})");
        let Checked::Valid(ty) = acc.type_ else {
            return Err(self.err(format!("{what}: invalid type")));
        };
        if ty != want {
            return Err(self.err(format!("{what}: type {ty:?}, expected {want:?}")));
        }
        let Checked::Valid(GenericComponentType(ct)) = acc.component_type else {
            return Err(self.err(format!("{what}: invalid componentType")));
        };
        if integer_only && ct == ComponentType::F32 {
            return Err(self.err(format!("{what}: float indices")));
        }
        let normalized = acc.normalized && !integer_only;
        let ncomp = ty.multiplicity();
        let count = usize::try_from(acc.count.0)
            .map_err(|_| self.err(format!("{what}: count {} is too large", acc.count.0)))?;
        let mut values = match acc.buffer_view {
            Some(v) => {
                let offset = usize::try_from(acc.byte_offset.map_or(0, |o| o.0))
                    .map_err(|_| self.err(format!("{what}: byteOffset is too large")))?;
                self.strided(v.value(), offset, None, count, ct, ncomp, normalized, &what)?
            }
            None => {
                if count > MAX_VIEWLESS_ELEMENTS {
                    return Err(self.err(format!(
                        "{what}: {count} elements without a buffer view (at most {MAX_VIEWLESS_ELEMENTS})"
                    )));
                }
                vec![0.0; count * ncomp]
            }
        };
        if let Some(sparse) = &acc.sparse {
            self.apply_sparse(sparse, &mut values, (ct, ncomp, normalized), &what)?;
        }
        Ok((values, ct))
    }

    /// Replaces the elements a sparse accessor names in `values` (the accessor's `count`
    /// elements of `ncomp` components of type `ct`, `normalized` or not).
    fn apply_sparse(
        &self,
        sparse: &json::accessor::sparse::Sparse,
        values: &mut [f64],
        (ct, ncomp, normalized): (ComponentType, usize, bool),
        what: &str,
    ) -> Result<(), ReadError> {
        let count = values.len() / ncomp.max(1);
        let n = usize::try_from(sparse.count.0)
            .map_err(|_| self.err(format!("{what}: sparse count is too large")))?;
        let Checked::Valid(json::accessor::IndexComponentType(it)) = sparse.indices.component_type
        else {
            return Err(self.err(format!("{what}: invalid sparse index type")));
        };
        let as_usize = |o: USize64| usize::try_from(o.0).unwrap_or(usize::MAX);
        let indices = self.strided(
            sparse.indices.buffer_view.value(),
            as_usize(sparse.indices.byte_offset),
            Some(it.size()),
            n,
            it,
            1,
            false,
            &format!("{what}, sparse indices"),
        )?;
        let replacements = self.strided(
            sparse.values.buffer_view.value(),
            as_usize(sparse.values.byte_offset),
            Some(ct.size() * ncomp),
            n,
            ct,
            ncomp,
            normalized,
            &format!("{what}, sparse values"),
        )?;
        for (&i, new) in indices.iter().zip(replacements.chunks_exact(ncomp)) {
            let slot = (i as usize)
                .checked_mul(ncomp)
                .and_then(|s| values.get_mut(s..s.checked_add(ncomp)?))
                .ok_or_else(|| {
                    self.err(format!("{what}: sparse index {i} is not below {count}"))
                })?;
            slot.copy_from_slice(new);
        }
        Ok(())
    }
}

/// One component at `at`, converted (and normalized, for normalized integers) to `f64`.
fn component(bytes: &[u8], at: usize, ty: ComponentType, normalized: bool) -> Option<f64> {
    let b = bytes.get(at..at.checked_add(ty.size())?)?;
    let raw = match ty {
        ComponentType::I8 => f64::from(i8::from_le_bytes(b.try_into().ok()?)),
        ComponentType::U8 => f64::from(u8::from_le_bytes(b.try_into().ok()?)),
        ComponentType::I16 => f64::from(i16::from_le_bytes(b.try_into().ok()?)),
        ComponentType::U16 => f64::from(u16::from_le_bytes(b.try_into().ok()?)),
        ComponentType::U32 => f64::from(u32::from_le_bytes(b.try_into().ok()?)),
        ComponentType::F32 => f64::from(f32::from_le_bytes(b.try_into().ok()?)),
    };
    Some(if normalized {
        match ty {
            ComponentType::I8 => (raw / 127.0).max(-1.0),
            ComponentType::U8 => raw / 255.0,
            ComponentType::I16 => (raw / 32767.0).max(-1.0),
            ComponentType::U16 => raw / 65535.0,
            ComponentType::U32 => raw / 4_294_967_295.0,
            ComponentType::F32 => raw,
        }
    } else {
        raw
    })
}
