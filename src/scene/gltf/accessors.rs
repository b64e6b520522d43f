//! Bounds checks on buffer views and accessors, done before the `gltf` reader touches them.

use super::Loader;
use crate::scene::error::SceneErrorKind as K;
use gltf::accessor::{DataType, Dimensions};

impl<'a> Loader<'a> {
    /// Bytes of a buffer view, bounds-checked.
    pub(super) fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&'a [u8], K> {
        let buf = self
            .buffers
            .get(view.buffer().index())
            .ok_or_else(|| K::Gltf(format!("bufferView {}: no such buffer", view.index())))?;
        let end = view.offset().checked_add(view.length());
        end.and_then(|e| buf.get(view.offset()..e)).ok_or_else(|| {
            K::Gltf(format!(
                "bufferView {}: range {}+{} exceeds buffer {} ({} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index(),
                buf.len()
            ))
        })
    }

    /// Checks that `count` elements of `elem` bytes with `stride`, from `offset`, fit in
    /// `view` (and the view in its buffer), exactly as the gltf reader will slice them.
    fn check_range(
        &self,
        what: &str,
        view: &gltf::buffer::View,
        offset: usize,
        count: usize,
        elem: usize,
    ) -> Result<(), K> {
        let bytes = self.view_bytes(view)?;
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(K::Gltf(format!("{what}: byteStride {stride} < element size {elem}")));
        }
        let last = count.checked_sub(1).ok_or_else(|| K::Gltf(format!("{what}: count is 0")))?;
        let end = stride
            .checked_mul(last)
            .and_then(|x| x.checked_add(elem))
            .and_then(|x| x.checked_add(offset));
        match end {
            Some(e) if e <= bytes.len() => Ok(()),
            _ => Err(K::Gltf(format!(
                "{what}: {count} elements of {elem} bytes (stride {stride}, offset {offset}) \
                 exceed bufferView {} ({} bytes)",
                view.index(),
                bytes.len()
            ))),
        }
    }

    /// Validates an accessor before handing it to the gltf reader (which would panic or
    /// `unreachable!()` on bad data). Returns `Ok(false)` if it has no data at all.
    pub(super) fn check_accessor(
        &self,
        acc: &gltf::Accessor,
        what: &str,
        types: &[DataType],
        dims: Dimensions,
    ) -> Result<bool, K> {
        let what = format!("{what} (accessor {})", acc.index());
        if !types.contains(&acc.data_type()) || acc.dimensions() != dims {
            return Err(K::Gltf(format!(
                "{what}: type {:?} {:?} not allowed here (expected {dims:?} of {types:?})",
                acc.dimensions(),
                acc.data_type()
            )));
        }
        let elem = acc.size();
        if acc.count() == 0 {
            return Err(K::Gltf(format!("{what}: count is 0")));
        }
        let mut has_data = false;
        if let Some(view) = acc.view() {
            self.check_range(&what, &view, acc.offset(), acc.count(), elem)?;
            has_data = true;
        }
        if let Some(sparse) = acc.sparse() {
            let n = sparse.count();
            let idx = sparse.indices();
            self.check_range(
                &format!("{what} sparse indices"),
                &idx.view(),
                idx.offset(),
                n,
                idx.index_type().size(),
            )?;
            let val = sparse.values();
            self.check_range(&format!("{what} sparse values"), &val.view(), val.offset(), n, elem)?;
            has_data = true;
        }
        Ok(has_data)
    }
}
