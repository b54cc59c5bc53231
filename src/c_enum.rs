//! Enums that the C ABI exposes, each declared once.
//!
//! `c_enum!` declares a Rust enum together with its C spelling: the variants' values, their C
//! names (`ENVLIGHT_FORMAT_RGBA8`, ...) and their documentation. From that one declaration come
//! the Rust type, the checked conversion from the plain integer a C caller passes
//! ([`CEnum::from_code`], so out-of-range values are representable and rejected), and the
//! `#define` block of `include/envlight.h` ([`header_block`], used by the header generator in
//! `tests/header.rs`). cbindgen cannot see through macros, which is why the header's constants come
//! from here rather than from `const` items. (rustls-ffi declares its enums with a macro in the same
//! spirit.) The C# package mirrors these values and checks them against the library in its tests.

/// A C-visible enum declared with `c_enum!`.
pub trait CEnum: Sized + Copy + 'static {
    /// Every variant, in declaration order.
    const ALL: &'static [Self];
    /// What the C side calls it, e.g. `envlight_frame.format` (for messages and the header).
    const C_FIELD: &'static str;
    /// The documentation of the type (the header's comment above its constants).
    const DOC: &'static str;
    /// The C name of the variant, e.g. `ENVLIGHT_FORMAT_RGBA8`.
    fn c_name(self) -> &'static str;
    /// The numeric value the C side uses.
    fn code(self) -> i64;
    /// The variant's documentation, one sentence or more.
    fn doc(self) -> &'static str;

    /// The variant with this numeric value, if any.
    fn from_code(code: i64) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.code() == code)
    }

    /// The variant for a value a C caller passed in `C_FIELD`, or `InvalidArgument` naming the
    /// field, the value and the accepted names.
    fn from_c(code: i64) -> Result<Self, crate::error::Error> {
        Self::from_code(code).ok_or_else(|| {
            let names: Vec<String> =
                Self::ALL.iter().map(|v| format!("{} ({})", v.c_name(), v.code())).collect();
            crate::error::Error::invalid_argument(format!(
                "{} is {code}; must be one of {}",
                Self::C_FIELD,
                names.join(", ")
            ))
        })
    }
}

/// Declares a C-visible enum once (module docs):
///
/// ```ignore
/// c_enum! {
///     /// Memory layout of one pixel.
///     pub enum PixelFormat: u32, c_field "envlight_frame.format", prefix "ENVLIGHT_FORMAT_" {
///         /// Bytes R, G, B, A (alpha ignored).
///         Rgba8 = 0, "RGBA8";
///     }
/// }
/// ```
macro_rules! c_enum {
    (
        $(#[doc = $tdoc:literal])*
        pub enum $name:ident : $repr:ty, c_field $field:literal, prefix $prefix:literal {
            $( $(#[doc = $vdoc:literal])* $variant:ident = $value:literal, $cname:literal; )+
        }
    ) => {
        $(#[doc = $tdoc])*
        #[repr($repr)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $name {
            $( $(#[doc = $vdoc])* $variant = $value, )+
        }

        impl $crate::c_enum::CEnum for $name {
            const ALL: &'static [Self] = &[$($name::$variant),+];
            const C_FIELD: &'static str = $field;
            const DOC: &'static str = concat!($($tdoc, "\n"),*);
            fn c_name(self) -> &'static str {
                match self { $($name::$variant => concat!($prefix, $cname)),+ }
            }
            fn code(self) -> i64 {
                self as $repr as i64
            }
            fn doc(self) -> &'static str {
                match self { $($name::$variant => concat!($($vdoc, "\n"),*)),+ }
            }
        }
    };
}
pub(crate) use c_enum;

/// The `#define` block of one enum in the header's doxygen style (what cbindgen writes for a
/// `const`), headed by a plain comment with the type's documentation.
fn block<E: CEnum>(out: &mut String) {
    out.push_str(&comment(E::DOC, "/*"));
    out.push('\n');
    for v in E::ALL {
        out.push_str(&comment(v.doc(), "/**"));
        out.push_str(&format!("#define {} {}\n\n", v.c_name(), v.code()));
    }
}

/// A C comment (`open` = `/**` for doxygen, `/*` for a plain one) of documentation lines as
/// rustdoc stores them (one leading space per line, which is dropped).
fn comment(doc: &str, open: &str) -> String {
    let mut out = format!("{open}\n");
    for line in doc.lines() {
        let line = line.strip_prefix(' ').unwrap_or(line);
        if line.is_empty() {
            out.push_str(" *\n");
        } else {
            out.push_str(&format!(" * {line}\n"));
        }
    }
    out.push_str(" */\n");
    out
}

/// The C constants of every enum of the ABI, for `include/envlight.h`: the status codes (with the
/// `envlight_status` typedef every function's `int32_t` result means), then the values of the
/// `envlight_config` and `envlight_frame` enum fields and the cube-map formats.
pub fn header_block() -> String {
    use crate::error::Status;
    use crate::estimator::Method;
    use crate::frame::{Encoding, Origin, PixelFormat};
    let mut out = String::from("\n");
    out.push_str(&comment(
        " A status code returned by every envlight function that can fail: 0 is success, positive\n \
         values are success with a note (outputs were written), negative values are errors (outputs\n \
         untouched, message in `envlight_last_error_message()`); see the ENVLIGHT_OK and\n \
         ENVLIGHT_ERR_* constants below.\n",
        "/**",
    ));
    out.push_str("typedef int32_t envlight_status;\n\n");
    block::<Status>(&mut out);
    block::<Method>(&mut out);
    block::<PixelFormat>(&mut out);
    block::<Origin>(&mut out);
    block::<Encoding>(&mut out);
    block::<crate::probe::cubemap::CubemapFormat>(&mut out);
    // cbindgen adds the blank lines that follow the block.
    out.truncate(out.trim_end().len());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Status;
    use crate::frame::PixelFormat;

    #[test]
    fn conversions_and_messages() {
        assert_eq!(PixelFormat::from_c(1).unwrap(), PixelFormat::Bgra8);
        let e = PixelFormat::from_c(7).unwrap_err();
        assert_eq!(e.status, Status::InvalidArgument);
        assert!(e.message.contains("envlight_frame.format is 7"), "{}", e.message);
        assert!(e.message.contains("ENVLIGHT_FORMAT_RGB8 (2)"), "{}", e.message);
        assert_eq!(PixelFormat::from_code(-1), None);
        assert_eq!(Status::from_code(-14), Some(Status::Panic));
    }

    #[test]
    fn header_block_has_every_constant_with_its_value_and_doc() {
        let h = header_block() + "\n";
        assert!(h.contains("typedef int32_t envlight_status;"));
        assert!(h.contains("/**\n * Success.\n */\n#define ENVLIGHT_OK 0\n"), "{h}");
        assert!(h.contains("#define ENVLIGHT_ERR_PANIC -14\n"));
        assert!(h.contains("#define ENVLIGHT_FORMAT_RGB8 2\n"));
        assert!(h.contains("#define ENVLIGHT_ORIGIN_BOTTOM_LEFT 1\n"));
        assert!(h.contains("#define ENVLIGHT_ENCODING_LINEAR 1\n"));
        assert!(h.contains("#define ENVLIGHT_METHOD_CLASSICAL 1\n"));
        // Each value once: no variant is declared twice.
        for s in Status::ALL {
            assert_eq!(h.matches(&format!("#define {} ", s.c_name())).count(), 1);
        }
    }
}
