//! Arbitrary bytes through the panorama decoder (.hdr / .exr) and, when they decode, through
//! the SH projection: a clear error or a sanitised, finite result.
use envlight_lab::panorama::Panorama;

pub fn run(data: &[u8]) {
    if let Ok(p) = Panorama::decode(data) {
        if p.width * p.height <= 1 << 20 {
            let sh = envlight::sh::project_equirect(&p.data, p.width, p.height);
            assert!(sh.is_finite());
        }
    }
}
