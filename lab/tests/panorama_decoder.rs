//! A short property-based run of the path the `panorama_decoder` fuzzer covers, so ordinary CI
//! sees it: arbitrary bytes (with and without a Radiance header) decode to a finite, non-negative
//! panorama whose SH projection is finite, or to an error status.
use envlight_lab::panorama::Panorama;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
    #[test]
    fn arbitrary_bytes_through_the_panorama_decoder(mut bytes in prop::collection::vec(any::<u8>(), 0..512), header in any::<bool>()) {
        if header {
            let mut h = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 8\n".to_vec();
            h.append(&mut bytes);
            bytes = h;
        }
        match Panorama::decode(&bytes) {
            Ok(p) => {
                prop_assert!(p.data.iter().all(|v| v.is_finite() && *v >= 0.0));
                prop_assert!(envlight::sh::project_equirect(&p.data, p.width, p.height).is_finite());
            }
            Err(e) => prop_assert!(e.code() < 0),
        }
    }
}
