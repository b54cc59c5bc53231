//! Enums that the C ABI exposes, each declared once.
//!
//! `c_enum!` declares a Rust enum together with its C spelling: the variants' values, their C
//! names (`ENVLIGHT_FORMAT_RGBA8`, ...) and their documentation. From that one declaration come
//! the Rust type, the checked conversion from the plain integer a C caller passes
//! ([`CEnum::from_code`], so out-of-range values are representable and rejected), and what the
//! header's `#define` block needs (names, values, documentation; the block is written by
//! `crate::ffi::header`, since cbindgen cannot see through macros). (rustls-ffi declares its
//! enums with a macro in the same spirit.) The C# package mirrors these values and checks them
//! against the library in its tests.
//!
//! A leaf: each module declares its own enums with [`c_enum!`] (`error::Status`,
//! `estimator::Method`, `frame::PixelFormat`, ...), and this file imports none of them. An
//! out-of-range value is an [`UnknownValue`], which `error` turns into `InvalidArgument`.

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

    /// The variant for a value a C caller passed in `C_FIELD`, or an [`UnknownValue`] naming the
    /// field, the value and the accepted names.
    fn from_c(code: i64) -> Result<Self, UnknownValue> {
        Self::from_code(code).ok_or_else(|| {
            let names: Vec<String> =
                Self::ALL.iter().map(|v| format!("{} ({})", v.c_name(), v.code())).collect();
            UnknownValue(format!("{} is {code}; must be one of {}", Self::C_FIELD, names.join(", ")))
        })
    }
}

/// A C caller passed a value that no variant has; the message names the field, the value and the
/// accepted names (`crate::error` makes it `InvalidArgument`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownValue(pub String);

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

#[cfg(test)]
mod tests {
    use super::*;

    c_enum! {
        /// A test enum.
        pub enum Fruit: u32, c_field "basket.fruit", prefix "FRUIT_" {
            /// Red.
            Apple = 0, "APPLE";
            /// Long.
            Banana = 1, "BANANA";
            /// Not contiguous with the others.
            Cherry = 7, "CHERRY";
        }
    }

    #[test]
    fn conversions_and_messages() {
        assert_eq!(Fruit::from_c(1).unwrap(), Fruit::Banana);
        assert_eq!(Fruit::from_code(7), Some(Fruit::Cherry));
        assert_eq!(Fruit::from_code(-1), None);
        let e = Fruit::from_c(2).unwrap_err();
        assert!(e.0.contains("basket.fruit is 2"), "{}", e.0);
        assert!(e.0.contains("FRUIT_CHERRY (7)"), "{}", e.0);
        assert_eq!(Fruit::Apple.c_name(), "FRUIT_APPLE");
        assert_eq!(Fruit::Banana.doc(), " Long.\n");
        assert_eq!(Fruit::DOC, " A test enum.\n");
        assert_eq!(Fruit::ALL, &[Fruit::Apple, Fruit::Banana, Fruit::Cherry]);
    }
}
