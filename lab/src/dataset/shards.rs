//! The `.npy` shards of a split (docs/DESIGN.md, "Dataset shards"): one NumPy array per field,
//! streamed as the views are rendered. The file format (magic, version, header dictionary and
//! its padding) is `npyz`'s; what is written here is only the data, little-endian in C order,
//! and float16 values are `half`'s conversion (round to nearest even).
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use half::f16;
use npyz::WriterBuilder;

use super::{View, FRAME_H, FRAME_W, LUV_H, LUV_W, N_NORMALS};
use envlight::error::Error;

/// A streaming writer of one NumPy `.npy` array (C order, little-endian): the header says
/// `descr` and `shape`, and [`NpyWriter::finish`] checks that exactly that much data came.
pub struct NpyWriter {
    out: BufWriter<File>,
    path: PathBuf,
    expected: u64,
    written: u64,
}

/// The `.npy` header of an array of NumPy type `descr` (e.g. `<f4`, `|u1`, `<f2`) and `shape`,
/// as `npyz` writes it: format 1.0, the data starting at a multiple of 64 bytes.
pub fn npy_header(descr: &str, shape: &[usize]) -> Result<Vec<u8>, Error> {
    let (header, _) = header_and_item_size(descr, shape)?;
    Ok(header)
}

fn header_and_item_size(descr: &str, shape: &[usize]) -> Result<(Vec<u8>, usize), Error> {
    let bad = |why: String| Error::invalid_argument(format!("npy type '{descr}': {why}"));
    let type_str: npyz::TypeStr = descr.parse().map_err(|e| bad(format!("{e}")))?;
    let item_size = type_str.num_bytes().ok_or_else(|| bad("no fixed size".into()))?;
    let shape: Vec<u64> = shape.iter().map(|&s| s as u64).collect();
    let mut header = Vec::new();
    npyz::WriteOptions::new_header_only()
        .dtype(npyz::DType::Plain(type_str))
        .shape(&shape)
        .writer(&mut header)
        .write_header_only()
        .map_err(|e| bad(e.to_string()))?;
    Ok((header, item_size))
}

impl NpyWriter {
    /// Creates `path` with the header of a `descr` array of `shape`; `item_size` is the size of
    /// one element in bytes (checked against `descr`).
    pub fn create(path: &Path, descr: &str, item_size: usize, shape: &[usize]) -> Result<Self, Error> {
        let (header, size) = header_and_item_size(descr, shape)?;
        if size != item_size {
            return Err(Error::invalid_argument(format!(
                "npy type '{descr}' has {size}-byte elements, not {item_size}"
            )));
        }
        let f = File::create(path).map_err(|e| Error::io_at("cannot create", path, e))?;
        let mut out = BufWriter::with_capacity(1 << 20, f);
        out.write_all(&header).map_err(|e| Error::io_at("cannot write", path, e))?;
        let expected = shape.iter().product::<usize>() as u64 * item_size as u64;
        Ok(NpyWriter { out, path: path.to_path_buf(), expected, written: 0 })
    }

    /// Appends raw little-endian element bytes.
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), Error> {
        self.written += bytes.len() as u64;
        self.out.write_all(bytes).map_err(|e| Error::io_at("cannot write", &self.path, e))
    }

    /// Appends `<f4` values.
    pub fn write_f32(&mut self, v: &[f32]) -> Result<(), Error> {
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.write(&bytes)
    }

    /// Appends `<f2` values, converted from f32 (round to nearest even).
    pub fn write_f16(&mut self, v: &[f32]) -> Result<(), Error> {
        let bytes: Vec<u8> = v.iter().flat_map(|x| f16::from_f32(*x).to_le_bytes()).collect();
        self.write(&bytes)
    }

    pub fn finish(mut self) -> Result<(), Error> {
        if self.written != self.expected {
            return Err(Error::invalid_argument(format!(
                "{}: wrote {} data bytes, header promises {}",
                self.path.display(),
                self.written,
                self.expected
            )));
        }
        self.out.flush().map_err(|e| Error::io_at("cannot write", &self.path, e))
    }
}

/// IEEE 754 binary16 bits of an f32, rounded to nearest even (`half`'s conversion; overflow
/// becomes ±inf, NaN stays NaN).
pub fn f32_to_f16_bits(v: f32) -> u16 {
    f16::from_f32(v).to_bits()
}

/// The f32 value of binary16 bits (`half`'s conversion), for readers of `S_luv.npy`.
pub fn f16_bits_to_f32(h: u16) -> f32 {
    f16::from_bits(h).to_f32()
}

/// The fields of a split, in the order of docs/DESIGN.md: `S_{field}.npy`.
const FIELDS: [&str; 5] = ["frames", "sh", "irr", "luv", "meta"];

/// The five shard writers of one split.
pub(super) struct SplitWriters {
    frames: NpyWriter,
    sh: NpyWriter,
    irr: NpyWriter,
    luv: NpyWriter,
    meta: NpyWriter,
}

impl SplitWriters {
    /// Creates the shards of `split` in `out` for `n` views.
    pub(super) fn create(out: &Path, split: &str, n: usize) -> Result<Self, Error> {
        let p = |s: &str| out.join(format!("{split}_{s}.npy"));
        Ok(SplitWriters {
            frames: NpyWriter::create(&p("frames"), "|u1", 1, &[n, FRAME_H, FRAME_W, 3])?,
            sh: NpyWriter::create(&p("sh"), "<f4", 4, &[n, 27])?,
            irr: NpyWriter::create(&p("irr"), "<f4", 4, &[n, N_NORMALS, 3])?,
            luv: NpyWriter::create(&p("luv"), "<f2", 2, &[n, LUV_H, LUV_W, 3])?,
            meta: NpyWriter::create(&p("meta"), "<f4", 4, &[n, 8])?,
        })
    }

    /// Removes the shards of `split` from `out`, if any (a split that now has no views has no
    /// files, not stale ones of an earlier run).
    pub(super) fn remove(out: &Path, split: &str) {
        for f in FIELDS {
            let _ = std::fs::remove_file(out.join(format!("{split}_{f}.npy")));
        }
    }

    pub(super) fn write(&mut self, v: &View) -> Result<(), Error> {
        self.frames.write(&v.frame)?;
        self.sh.write_f32(&v.sh.to_packed())?;
        self.irr.write_f32(v.irr.as_flattened())?;
        self.luv.write_f16(v.luv.as_flattened())?;
        self.meta.write_f32(&v.params.meta_row())
    }

    pub(super) fn finish(self) -> Result<(), Error> {
        self.frames.finish()?;
        self.sh.finish()?;
        self.irr.finish()?;
        self.luv.finish()?;
        self.meta.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What numpy's `np.load` requires, and what the shards looked like when they were written
    /// by hand: format 1.0, the dictionary with `descr`, C order and the shape, the data at a
    /// multiple of 64 bytes.
    #[test]
    fn npy_header_layout() {
        let h = npy_header("<f4", &[3, 27]).unwrap();
        assert_eq!(h.len() % 64, 0);
        assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
        assert_eq!(u16::from_le_bytes([h[8], h[9]]) as usize, h.len() - 10);
        let s = String::from_utf8_lossy(&h[10..]);
        assert!(s.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 27"), "{s}");
        assert!(s.ends_with('\n'));
        let one = npy_header("|u1", &[5]).unwrap();
        assert!(String::from_utf8_lossy(&one).contains("'shape': (5,"));
        assert!(npy_header("<x9", &[1]).is_err());
    }

    #[test]
    fn writer_checks_sizes_and_round_trips_through_npyz() {
        let dir = std::env::temp_dir().join(format!("envlight-npy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.npy");
        assert!(NpyWriter::create(&path, "<f4", 2, &[2]).is_err(), "item size must match");
        let mut w = NpyWriter::create(&path, "<f2", 2, &[2, 3]).unwrap();
        w.write_f16(&[0.0, 1.0, -2.0, 65504.0, 1e-8, 0.333_333_34]).unwrap();
        w.finish().unwrap();
        let f = npyz::NpyFile::new(std::fs::File::open(&path).unwrap()).unwrap();
        assert_eq!(f.shape(), &[2, 3]);
        let v: Vec<f16> = f.into_vec().unwrap();
        let bits: Vec<u16> = v.iter().map(|h| h.to_bits()).collect();
        assert_eq!(bits, [0x0000, 0x3c00, 0xc000, 0x7bff, 0x0000, 0x3555]);
        let mut short = NpyWriter::create(&path, "<f4", 4, &[2]).unwrap();
        short.write_f32(&[1.0]).unwrap();
        assert!(short.finish().is_err(), "fewer values than the header promises");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
