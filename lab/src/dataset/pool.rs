//! The panorama pool of a run: which files a folder holds, which of them are indoor scenes, and
//! the split of each (module docs of [`super`], "Splits"). [`PanoramaPool::load`] is the one
//! "list, then split" of the lab: `envlight dataset`, `envlight eval` (the evaluated panoramas
//! and the mean prior's) and `envlight synth --outdoor-pool` all go through it, so a panorama
//! is in the same split everywhere for the same seed and fractions.
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use crate::random::{fnv1a64, splitmix64};
use envlight::error::Error;

/// The panoramas of a folder with the split of each.
#[derive(Clone, Debug)]
pub struct PanoramaPool {
    pub dir: PathBuf,
    /// The `.hdr`/`.exr` file names, sorted (the first `limit` of them when limited).
    pub names: Vec<String>,
    /// `indoor` flags from the folder's `manifest.json`, when it has them (the split is then
    /// stratified by them).
    pub indoor: Option<HashMap<String, bool>>,
    /// The split ("train", "val" or "test") of every name.
    pub splits: BTreeMap<String, &'static str>,
}

impl PanoramaPool {
    /// Lists `dir` ([`list_panoramas`]), keeps the first `limit` names (0 = all) and splits them
    /// ([`assign_splits`] with `seed` and the (train, val) `fractions`).
    pub fn load(dir: &Path, seed: u64, fractions: (f64, f64), limit: usize) -> Result<Self, Error> {
        let mut names: Vec<String> = list_panoramas(dir)?.iter().map(|p| file_name(p)).collect();
        if limit > 0 {
            names.truncate(limit);
        }
        let indoor = read_indoor_flags(dir);
        let splits = assign_splits(&names, indoor.as_ref(), seed, fractions);
        Ok(PanoramaPool { dir: dir.to_path_buf(), names, indoor, splits })
    }

    /// The names in `split` ("train", "val", "test", or "all" for every name), sorted.
    pub fn members(&self, split: &str) -> Vec<String> {
        self.names.iter().filter(|n| split == "all" || self.splits[*n] == split).cloned().collect()
    }
}

/// The file name of `path` as a string (empty when it has none).
pub(super) fn file_name(path: &Path) -> String {
    path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// `.hdr` / `.exr` files directly in `dir`, sorted by file name.
pub fn list_panoramas(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let rd = std::fs::read_dir(dir).map_err(|e| Error::io_at("cannot list", dir, e))?;
    let mut out: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .map(|e| {
                        let e = e.to_string_lossy().to_ascii_lowercase();
                        e == "hdr" || e == "exr"
                    })
                    .unwrap_or(false)
        })
        .collect();
    out.sort_by_key(|p| file_name(p));
    if out.is_empty() {
        return Err(Error::invalid_argument(format!("no .hdr/.exr panoramas in {}", dir.display())));
    }
    Ok(out)
}

/// `indoor` flags from `dir/manifest.json` (`files[].file` + `files[].indoor`), if present.
pub fn read_indoor_flags(dir: &Path) -> Option<HashMap<String, bool>> {
    let text = std::fs::read_to_string(dir.join("manifest.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let mut out = HashMap::new();
    for f in v.get("files")?.as_array()? {
        if let (Some(file), Some(indoor)) =
            (f.get("file").and_then(|x| x.as_str()), f.get("indoor").and_then(|x| x.as_bool()))
        {
            out.insert(file.to_string(), indoor);
        }
    }
    (!out.is_empty()).then_some(out)
}

pub const SPLITS: [&str; 3] = ["train", "val", "test"];

/// Assigns each name to "train" / "val" / "test" (module docs). `fractions` = (train, val);
/// test gets the rest.
pub fn assign_splits(
    names: &[String],
    indoor: Option<&HashMap<String, bool>>,
    seed: u64,
    fractions: (f64, f64),
) -> BTreeMap<String, &'static str> {
    let mut strata: BTreeMap<u8, Vec<&String>> = BTreeMap::new();
    for n in names {
        let key = match indoor.and_then(|m| m.get(n)) {
            Some(true) => 1,
            Some(false) => 2,
            None => 0,
        };
        strata.entry(key).or_default().push(n);
    }
    let mut out = BTreeMap::new();
    for (_, mut group) in strata {
        group.sort_by(|a, b| {
            let (ha, hb) = (splitmix64(seed ^ fnv1a64(a)), splitmix64(seed ^ fnv1a64(b)));
            ha.cmp(&hb).then_with(|| a.cmp(b))
        });
        let n = group.len();
        let n_train = ((fractions.0 * n as f64).round() as usize).min(n);
        let n_val = ((fractions.1 * n as f64).round() as usize).min(n - n_train);
        for (i, name) in group.into_iter().enumerate() {
            let s = if i < n_train {
                "train"
            } else if i < n_train + n_val {
                "val"
            } else {
                "test"
            };
            out.insert(name.clone(), s);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_are_disjoint_deterministic_and_stratified() {
        let names: Vec<String> = (0..40).map(|i| format!("pano_{i:02}.hdr")).collect();
        let indoor: HashMap<String, bool> =
            names.iter().enumerate().map(|(i, n)| (n.clone(), i % 4 == 0)).collect();
        let a = assign_splits(&names, Some(&indoor), 7, (0.7, 0.15));
        let b = assign_splits(&names, Some(&indoor), 7, (0.7, 0.15));
        assert_eq!(a, b);
        assert_eq!(a.len(), 40);
        let count = |s: &str, ind: bool| a.iter().filter(|(n, v)| **v == s && indoor[*n] == ind).count();
        assert_eq!(count("train", true), 7); // 10 indoor
        assert_eq!(count("val", true), 2);
        assert_eq!(count("train", false), 21); // 30 outdoor
        let c = assign_splits(&names, None, 8, (0.7, 0.15));
        assert_ne!(a, c, "seed changes the split");
    }
}
