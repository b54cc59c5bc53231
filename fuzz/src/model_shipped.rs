//! The shipped model (`model/envlight.onnx`, 4 MB, 711 nodes) with structure-aware mutations of
//! its protobuf, through the same checks as `model_loader`.
//!
//! Random byte flips of the file would nearly all land in the weights (97% of its bytes), which
//! ONNX Runtime reads without interpreting. Instead the file is walked once as protobuf: every
//! byte of a field key, a length prefix, a varint or fixed value, and of every short
//! length-delimited leaf (names, op types, metadata, attribute strings) is a *structural
//! position*; nested messages are found by parsing every length-delimited payload that parses
//! completely. The fuzz input is an edit script over those positions: set, flip a bit, insert,
//! delete a byte, or truncate there. The mutated bytes (a full 4 MB model) go to
//! `Model::from_bytes`, so the size is the shipped one, not a fuzzing-sized stand-in.
//!
//! Every input that still parses costs a full ONNX Runtime session of the 711-node graph (about
//! 0.1 s here), so this target runs far fewer executions than the others. What does not need one:
//! a model this process has already checked. Session creation, the contract checks and inference
//! are deterministic functions of the bytes, so a model seen before (most often the shipped model
//! itself: edit scripts that decode to nothing, or edits that rewrite a byte with its own value)
//! is not checked again; a 64-bit hash of the bytes ([`seen_before`]) tells, in well under a
//! millisecond.
use std::collections::HashSet;
use std::sync::{Mutex, OnceLock};

use arbitrary::{Arbitrary, Unstructured};

#[derive(Arbitrary, Debug)]
enum Edit {
    Set { at: u32, byte: u8 },
    Flip { at: u32, bit: u8 },
    Insert { at: u32, byte: u8 },
    Delete { at: u32 },
    Truncate { at: u32 },
}

struct Shipped {
    bytes: Vec<u8>,
    positions: Vec<u32>,
}

fn shipped() -> &'static Shipped {
    static S: OnceLock<Shipped> = OnceLock::new();
    S.get_or_init(|| {
        let bytes =
            std::fs::read(crate::repo_root().join("model/envlight.onnx")).expect("model/envlight.onnx");
        let mut positions = Vec::new();
        assert!(walk(&bytes, 0, &mut positions, 0), "the shipped model parses as protobuf");
        positions.sort_unstable();
        positions.dedup();
        Shipped { bytes, positions }
    })
}

/// The number of structural positions of the shipped model (for the report).
pub fn structural_positions() -> usize {
    shipped().positions.len()
}

fn varint(b: &[u8], mut i: usize) -> Option<(u64, usize)> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let byte = *b.get(i)?;
        i += 1;
        v |= u64::from(byte & 0x7f) << shift;
        if byte & 0x80 == 0 {
            return Some((v, i));
        }
    }
    None
}

/// Parses `b` as a protobuf message, pushing the structural positions (offset by `base`) when it
/// parses completely. `depth` bounds the recursion.
fn walk(b: &[u8], base: usize, out: &mut Vec<u32>, depth: u32) -> bool {
    if depth > 32 {
        return false;
    }
    let mark = out.len();
    let mut i = 0;
    let push =
        |out: &mut Vec<u32>, from: usize, to: usize| out.extend((base + from..base + to).map(|p| p as u32));
    while i < b.len() {
        let Some((key, after_key)) = varint(b, i) else {
            out.truncate(mark);
            return false;
        };
        if key >> 3 == 0 {
            out.truncate(mark);
            return false;
        }
        push(out, i, after_key);
        let next = match key & 7 {
            0 => varint(b, after_key).map(|(_, e)| {
                push(out, after_key, e);
                e
            }),
            1 => Some(after_key + 8).filter(|e| *e <= b.len()).inspect(|e| push(out, after_key, *e)),
            5 => Some(after_key + 4).filter(|e| *e <= b.len()).inspect(|e| push(out, after_key, *e)),
            2 => varint(b, after_key).and_then(|(len, start)| {
                let end = start.checked_add(usize::try_from(len).ok()?)?;
                if end > b.len() {
                    return None;
                }
                push(out, after_key, start);
                let payload = &b[start..end];
                if !walk(payload, base + start, out, depth + 1) && payload.len() <= 64 {
                    push(out, start, end);
                }
                Some(end)
            }),
            _ => None,
        };
        match next {
            Some(n) => i = n,
            None => {
                out.truncate(mark);
                return false;
            }
        }
    }
    true
}

/// True when a model with exactly these bytes was checked by this process already (FNV-1a over
/// 8-byte words, with the length; a collision would only skip one check).
fn seen_before(bytes: &[u8]) -> bool {
    static SEEN: OnceLock<Mutex<HashSet<u64>>> = OnceLock::new();
    let mut h = 0xcbf2_9ce4_8422_2325u64 ^ bytes.len() as u64;
    let mut words = bytes.chunks_exact(8);
    for w in &mut words {
        h = (h ^ u64::from_le_bytes(w.try_into().expect("8 bytes"))).wrapping_mul(0x0100_0000_01b3);
    }
    for &b in words.remainder() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    !SEEN.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner()).insert(h)
}

pub fn run(data: &[u8]) {
    crate::use_repo_runtime();
    let s = shipped();
    let mut u = Unstructured::new(data);
    let Ok(edits) = Vec::<Edit>::arbitrary(&mut u) else { return };
    let mut bytes = s.bytes.clone();
    let pos = |at: u32, len: usize| (s.positions[at as usize % s.positions.len()] as usize).min(len);
    for e in edits.iter().take(8) {
        match *e {
            Edit::Set { at, byte } => {
                let p = pos(at, bytes.len());
                if p < bytes.len() {
                    bytes[p] = byte;
                }
            }
            Edit::Flip { at, bit } => {
                let p = pos(at, bytes.len());
                if p < bytes.len() {
                    bytes[p] ^= 1 << (bit % 8);
                }
            }
            Edit::Insert { at, byte } => {
                let p = pos(at, bytes.len());
                bytes.insert(p, byte);
            }
            Edit::Delete { at } => {
                let p = pos(at, bytes.len());
                if p < bytes.len() {
                    bytes.remove(p);
                }
            }
            Edit::Truncate { at } => {
                let p = pos(at, bytes.len());
                bytes.truncate(p);
            }
        }
    }
    if seen_before(&bytes) {
        return;
    }
    crate::model_loader::check(&bytes);
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_shipped_model_has_structure_to_mutate() {
        let n = super::structural_positions();
        // 711 nodes with names, inputs, outputs and attributes: tens of thousands of positions,
        // but far fewer than the 4 MB of the file (the weights are not structure).
        assert!(n > 10_000 && n < 1_000_000, "{n}");
    }
}
