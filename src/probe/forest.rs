//! Gradient-boosted regression trees, evaluated in Rust: the hidden-light model's form
//! ([`super::hidden`]). Trained by LightGBM (`training/clip_trees.py`), exported to the small
//! binary format below, embedded in the library (`model/clip_trees.bin`, `include_bytes!`).
//!
//! Why not ONNX Runtime (its `ai.onnx.ml` TreeEnsemble): a frame has a few dozen blobs, each a
//! walk of a few hundred nodes — microseconds — while a session run costs tens of microseconds
//! and allocates its output tensors on every call; an evaluator of twenty lines costs neither,
//! runs when ONNX Runtime is missing (the classical fallback keeps the clip estimate), and is
//! bit-exact between the lab that scores it and the library that ships it.
//!
//! # File format (little-endian)
//! ```text
//! magic  b"ENVLTREE"            version u32 = 1
//! n_features u32, then per feature: name (u16 length, UTF-8)
//! n_heads u32, then per head: name (u16 length, UTF-8), base f32, n_trees u32,
//!   per tree: n_nodes u32, then per node: feature u16 (0xFFFF = leaf), left u16, right u16,
//!   value f32 (the threshold of a split, the output of a leaf)
//! n_checks u32, then per check: n_features f32 inputs, n_heads f32 outputs
//! ```
//! A split sends `x` left when `x <= threshold`; thresholds are LightGBM's f64 values rounded
//! down to f32, which keeps every comparison of an f32 feature exact. Child indices are within
//! their tree. The checks are rows with LightGBM's own predictions, written at export: the test
//! of this module requires the embedded model to reproduce them.

use crate::error::Error;

/// Marks a leaf in [`Node::feature`].
const LEAF: u32 = u32::MAX;
const MAGIC: &[u8; 8] = b"ENVLTREE";
/// Bounds on what a model file may ask for (a corrupt file must not allocate without limit).
const MAX_NODES: usize = 1 << 20;
const MAX_HEADS: usize = 16;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    feature: u32,
    left: u32,
    right: u32,
    value: f32,
}

/// One output: `base + Σ_trees leaf(x)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Head {
    pub name: String,
    base: f32,
    /// Root node of each tree in [`Forest::nodes`].
    roots: Vec<u32>,
}

/// A parsed model: its feature names, heads, nodes and check rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Forest {
    pub features: Vec<String>,
    pub heads: Vec<Head>,
    nodes: Vec<Node>,
    /// (inputs, expected outputs) written at export.
    pub checks: Vec<(Vec<f32>, Vec<f32>)>,
}

/// A bounds-checked reader of the file.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], Error> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| Error::model_invalid("clip trees: the file ends early"))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u16(&mut self) -> Result<u16, Error> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().expect("2 bytes")))
    }
    fn u32(&mut self) -> Result<u32, Error> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    fn f32(&mut self) -> Result<f32, Error> {
        let v = f32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes"));
        if v.is_finite() {
            Ok(v)
        } else {
            Err(Error::model_invalid("clip trees: a non-finite number"))
        }
    }
    fn count(&mut self, most: usize, what: &str) -> Result<usize, Error> {
        let n = self.u32()? as usize;
        if n > most {
            return Err(Error::model_invalid(format!("clip trees: {n} {what} (at most {most})")));
        }
        Ok(n)
    }
    fn name(&mut self) -> Result<String, Error> {
        let n = self.u16()? as usize;
        String::from_utf8(self.take(n)?.to_vec())
            .map_err(|_| Error::model_invalid("clip trees: a name is not UTF-8"))
    }
}

impl Forest {
    /// Parses a model file (module docs). `ModelInvalid` for anything malformed: a bad magic
    /// or version, a truncated file, a child or feature index out of range, a cycle, a
    /// non-finite value.
    pub fn parse(bytes: &[u8]) -> Result<Forest, Error> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(8)? != MAGIC || r.u32()? != 1 {
            return Err(Error::model_invalid("clip trees: not an envlight tree file of version 1"));
        }
        let nf = r.count(1024, "features")?;
        let features = (0..nf).map(|_| r.name()).collect::<Result<Vec<_>, _>>()?;
        let nh = r.count(MAX_HEADS, "heads")?;
        let mut heads = Vec::with_capacity(nh);
        let mut nodes: Vec<Node> = Vec::new();
        for _ in 0..nh {
            let name = r.name()?;
            let base = r.f32()?;
            let nt = r.count(MAX_NODES, "trees")?;
            let mut roots = Vec::with_capacity(nt);
            for _ in 0..nt {
                let nn = r.count(u16::MAX as usize, "nodes in a tree")?;
                if nn == 0 || nodes.len() + nn > MAX_NODES {
                    return Err(Error::model_invalid("clip trees: an empty tree or too many nodes"));
                }
                let root = nodes.len() as u32;
                for i in 0..nn {
                    let (f, left, right, value) = (r.u16()?, r.u16()? as usize, r.u16()? as usize, r.f32()?);
                    let feature = if f == u16::MAX {
                        LEAF
                    } else if (f as usize) < nf && left > i && right > i && left < nn && right < nn {
                        // Children after their parent: no cycles, every walk ends at a leaf.
                        u32::from(f)
                    } else {
                        return Err(Error::model_invalid(
                            "clip trees: a split's feature or child is out of range",
                        ));
                    };
                    nodes.push(Node { feature, left: root + left as u32, right: root + right as u32, value });
                }
                roots.push(root);
            }
            heads.push(Head { name, base, roots });
        }
        let nc = r.count(4096, "checks")?;
        let mut checks = Vec::with_capacity(nc);
        for _ in 0..nc {
            let x = (0..nf).map(|_| r.f32()).collect::<Result<Vec<_>, _>>()?;
            let y = (0..nh).map(|_| r.f32()).collect::<Result<Vec<_>, _>>()?;
            checks.push((x, y));
        }
        if r.at != bytes.len() {
            return Err(Error::model_invalid("clip trees: bytes after the last check"));
        }
        Ok(Forest { features, heads, nodes, checks })
    }

    /// The index of the head called `name`.
    pub fn head(&self, name: &str) -> Option<usize> {
        self.heads.iter().position(|h| h.name == name)
    }

    /// Head `h` at feature row `x` (`x.len()` = the model's features; checked by the caller once,
    /// against [`Forest::features`]).
    pub fn predict(&self, h: usize, x: &[f32]) -> f32 {
        let head = &self.heads[h];
        let mut sum = head.base;
        for &root in &head.roots {
            let mut n = &self.nodes[root as usize];
            while n.feature != LEAF {
                let next = if x[n.feature as usize] <= n.value { n.left } else { n.right };
                n = &self.nodes[next as usize];
            }
            sum += n.value;
        }
        sum
    }

    /// Head `h` at every row of `rows` into `out` (`out.len() == rows.len()`), tree after tree:
    /// each tree's nodes are read once for all the rows, so they stay in cache (walking the
    /// whole forest row by row misses it on every tree).
    pub fn predict_rows<const N: usize>(&self, h: usize, rows: &[[f32; N]], out: &mut [f32]) {
        let head = &self.heads[h];
        out.fill(head.base);
        for &root in &head.roots {
            for (x, o) in rows.iter().zip(out.iter_mut()) {
                let mut n = &self.nodes[root as usize];
                while n.feature != LEAF {
                    let next = if x[n.feature as usize] <= n.value { n.left } else { n.right };
                    n = &self.nodes[next as usize];
                }
                *o += n.value;
            }
        }
    }

    /// Total nodes (for the cost note).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file of one feature "x" and one head "y" = 1 + (x <= 0.5 ? −1 : 2), with one check.
    fn tiny(check: (f32, f32)) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&1u32.to_le_bytes());
        b.extend_from_slice(&1u32.to_le_bytes());
        b.extend_from_slice(&1u16.to_le_bytes());
        b.extend_from_slice(b"x");
        b.extend_from_slice(&1u32.to_le_bytes());
        b.extend_from_slice(&1u16.to_le_bytes());
        b.extend_from_slice(b"y");
        b.extend_from_slice(&1.0f32.to_le_bytes());
        b.extend_from_slice(&1u32.to_le_bytes()); // one tree
        b.extend_from_slice(&3u32.to_le_bytes()); // three nodes
        for (f, l, r, v) in [(0u16, 1u16, 2u16, 0.5f32), (u16::MAX, 0, 0, -1.0), (u16::MAX, 0, 0, 2.0)] {
            b.extend_from_slice(&f.to_le_bytes());
            b.extend_from_slice(&l.to_le_bytes());
            b.extend_from_slice(&r.to_le_bytes());
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&1u32.to_le_bytes());
        b.extend_from_slice(&check.0.to_le_bytes());
        b.extend_from_slice(&check.1.to_le_bytes());
        b
    }

    #[test]
    fn a_stump_evaluates_and_its_split_is_inclusive() {
        let f = Forest::parse(&tiny((0.25, 0.0))).unwrap();
        assert_eq!((f.features.clone(), f.head("y"), f.node_count()), (vec!["x".to_string()], Some(0), 3));
        assert_eq!(f.predict(0, &[0.5]), 0.0, "x <= threshold goes left");
        assert_eq!(f.predict(0, &[0.500_001]), 3.0);
        assert_eq!(f.checks, vec![(vec![0.25], vec![0.0])]);
        let mut out = [9.0; 3];
        f.predict_rows(0, &[[0.5], [0.6], [-1.0]], &mut out);
        assert_eq!(out, [0.0, 3.0, 0.0], "rows at once: the same sums");
    }

    #[test]
    fn malformed_files_are_model_invalid() {
        let good = tiny((0.0, 0.0));
        let mut cases: Vec<Vec<u8>> =
            vec![Vec::new(), good[..good.len() - 1].to_vec(), [good.clone(), vec![0]].concat()];
        let mut bad_magic = good.clone();
        bad_magic[0] = b'X';
        cases.push(bad_magic);
        // The split's left child pointing at itself (a cycle), and a feature out of range.
        let node0 = 8 + 4 + 4 + 2 + 1 + 4 + 2 + 1 + 4 + 4 + 4;
        let mut cycle = good.clone();
        cycle[node0 + 2..node0 + 4].copy_from_slice(&0u16.to_le_bytes());
        cases.push(cycle);
        let mut feature = good.clone();
        feature[node0..node0 + 2].copy_from_slice(&3u16.to_le_bytes());
        cases.push(feature);
        let mut nan = good.clone();
        nan[node0 + 6..node0 + 10].copy_from_slice(&f32::NAN.to_le_bytes());
        cases.push(nan);
        for c in cases {
            let e = Forest::parse(&c).unwrap_err();
            assert_eq!(e.status, crate::error::Status::ModelInvalid, "{e}");
        }
    }
}
