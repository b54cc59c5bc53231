//! Structs the caller allocates, and how they grow without breaking old callers (the ABI's
//! `struct_size` rule, after Win32's `cbSize`).
//!
//! Every struct a caller allocates (`envlight_config`, `envlight_frame`, `envlight_result`) begins
//! with `uint32_t struct_size`, which the caller sets to `sizeof` of the struct as *its* header
//! declares it (`ENVLIGHT_CONFIG_INIT` and friends). The library then uses exactly the fields
//! that lie wholly within those bytes:
//! * reading, every other field takes its default;
//! * writing, every other byte is left alone, and so is `struct_size` itself;
//! * a `struct_size` below the struct's minimum (the end of the last field every caller must
//!   pass; 0 included) is `ENVLIGHT_ERR_INVALID_ARGUMENT`, and nothing is read past
//!   `struct_size` or written at all;
//! * a `struct_size` larger than this library knows (a caller built against a newer header) is
//!   accepted: the fields it does not know are ignored on input and left untouched on output.
//!
//! So one table per struct, [`Layout`] (made by `caller_sized!` from the field names), is all
//! that knows the offsets, and the struct's `Default`-like value supplies the defaults. A field a
//! later release appends needs nothing but its name at the end of the table. That table is
//! checked against the compiler's layout in the tests below, so a field cannot be left out.

use crate::error::Error;

/// One field of a caller-sized struct.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    pub name: &'static str,
    pub offset: usize,
    pub size: usize,
    pub align: usize,
}

impl Field {
    const fn end(&self) -> usize {
        self.offset + self.size
    }
}

/// The layout of a caller-sized struct: every field after `struct_size`, in order, and the
/// smallest `struct_size` accepted.
#[derive(Debug)]
pub struct Layout {
    /// The C name, for messages.
    pub c_name: &'static str,
    /// The initialiser macro of the header, for messages.
    pub init_macro: &'static str,
    /// Every field after `struct_size`, in declaration order.
    pub fields: &'static [Field],
    /// The last field every caller must pass; `struct_size` must reach its end.
    pub required_through: &'static str,
    /// `struct_size`'s minimum: the end of `required_through`.
    pub min_size: usize,
}

impl Layout {
    /// The number of leading bytes of the caller's struct that the library uses: the end of the
    /// last field lying wholly within `struct_size` (never a part of a field).
    pub fn used_bytes(&self, struct_size: usize) -> usize {
        self.fields.iter().map(Field::end).filter(|&e| e <= struct_size).max().unwrap_or(SIZE_FIELD)
    }
}

/// Bytes of the leading `uint32_t struct_size`.
const SIZE_FIELD: usize = std::mem::size_of::<u32>();

/// A `#[repr(C)]` struct whose first field is `struct_size: u32`, described by [`Layout`].
///
/// # Safety
/// Implementors are `#[repr(C)]`, begin with `struct_size: u32`, hold only plain data (every bit
/// pattern valid) and their `LAYOUT` lists their fields as the compiler lays them out (checked
/// by `layout_matches_the_compiler` in the tests).
pub unsafe trait CallerSized: Copy {
    const LAYOUT: Layout;
}

/// `size_of` / `align_of` of a field's type, for `caller_sized!` (a closure names the field).
pub const fn size_of_field<T, F>(_: fn(&T) -> &F) -> usize {
    std::mem::size_of::<F>()
}
pub const fn align_of_field<T, F>(_: fn(&T) -> &F) -> usize {
    std::mem::align_of::<F>()
}

/// `caller_sized!(T, "ENVLIGHT_T_INIT", required through f3, [f1, f2, f3, f4])` implements
/// [`CallerSized`] for `T` from its field names (every field after `struct_size`, in order).
macro_rules! caller_sized {
    ($t:ident, $init:literal, required through $min:ident, [$($f:ident),+ $(,)?]) => {
        // SAFETY: the tests check the table against the compiler's layout; the structs are
        // `#[repr(C)]` plain data beginning with `struct_size: u32`.
        unsafe impl $crate::ffi::sized::CallerSized for $t {
            const LAYOUT: $crate::ffi::sized::Layout = $crate::ffi::sized::Layout {
                c_name: stringify!($t),
                init_macro: $init,
                fields: &[$($crate::ffi::sized::Field {
                    name: stringify!($f),
                    offset: std::mem::offset_of!($t, $f),
                    size: $crate::ffi::sized::size_of_field(|s: &$t| &s.$f),
                    align: $crate::ffi::sized::align_of_field(|s: &$t| &s.$f),
                }),+],
                required_through: stringify!($min),
                min_size: std::mem::offset_of!($t, $min) + $crate::ffi::sized::size_of_field(|s: &$t| &s.$min),
            };
        }
    };
}
pub(crate) use caller_sized;

/// The caller's `struct_size` at `p`, checked against the minimum; `what` names the argument.
///
/// Safety: `p` is non-null and its first 4 bytes are readable.
unsafe fn checked_size<T: CallerSized>(p: *const T, what: &str) -> Result<usize, Error> {
    let size = std::ptr::read_unaligned(p as *const u32) as usize;
    let l = &T::LAYOUT;
    if size < l.min_size {
        return Err(Error::invalid_argument(format!(
            "{what}->struct_size is {size}; an {} must be at least {} bytes (through `{}`); set it to \
             sizeof({}), e.g. with {}",
            l.c_name, l.min_size, l.required_through, l.c_name, l.init_macro
        )));
    }
    Ok(l.used_bytes(size))
}

/// Reads the caller's struct: the fields within its `struct_size` over `defaults`.
///
/// # Safety
/// `p` is non-null and points to `struct_size` readable bytes (at least 4).
pub unsafe fn read<T: CallerSized>(p: *const T, defaults: T, what: &str) -> Result<T, Error> {
    let n = checked_size(p, what)?;
    let mut v = defaults;
    // Byte copies: nothing past `n` is read, and any bit pattern is a valid `T`.
    std::ptr::copy_nonoverlapping(p as *const u8, &mut v as *mut T as *mut u8, n);
    Ok(v)
}

/// A caller's output struct whose `struct_size` has been checked; written only by [`Self::write`],
/// so that a bad size is reported before any work is done and nothing is written on error.
pub struct Output<T: CallerSized> {
    p: *mut T,
    used: usize,
}

impl<T: CallerSized> Output<T> {
    /// Checks the output struct's `struct_size` (reads those 4 bytes only).
    ///
    /// # Safety
    /// `p` is non-null and points to `struct_size` writable bytes (at least 4), which stay
    /// writable until [`Self::write`].
    pub unsafe fn new(p: *mut T, what: &str) -> Result<Self, Error> {
        let used = checked_size(p, what)?;
        Ok(Output { p, used })
    }

    /// Writes the fields within the caller's `struct_size` (never `struct_size` itself).
    pub fn write(self, v: &T) {
        // SAFETY: `new`'s contract: `used` ≤ struct_size writable bytes at `p`.
        unsafe {
            std::ptr::copy_nonoverlapping(
                (v as *const T as *const u8).add(SIZE_FIELD),
                (self.p as *mut u8).add(SIZE_FIELD),
                self.used - SIZE_FIELD,
            );
        }
    }
}

/// The `struct_size` a caller built against this library's header sets.
pub const fn full_size<T: CallerSized>() -> u32 {
    std::mem::size_of::<T>() as u32
}

/// All zero but `struct_size` = [`full_size`]: what the header's `ENVLIGHT_*_INIT` macros give.
pub fn zeroed_with_size<T: CallerSized>() -> T {
    // SAFETY: `CallerSized` types are plain data (all-zero is valid) beginning with a `u32`.
    unsafe {
        let mut v: T = std::mem::zeroed();
        std::ptr::write(&mut v as *mut T as *mut u32, full_size::<T>());
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::types::{envlight_config, envlight_frame, envlight_result};

    /// The table lists every field, in order, as `#[repr(C)]` lays them out: recomputing the C
    /// layout from the table's sizes and alignments gives each field's offset and the size.
    fn layout_matches_the_compiler<T: CallerSized>() {
        let l = &T::LAYOUT;
        let align_up = |x: usize, a: usize| x.div_ceil(a) * a;
        let (mut end, mut max_align) = (SIZE_FIELD, std::mem::align_of::<u32>());
        for f in l.fields {
            assert_eq!(
                f.offset,
                align_up(end, f.align),
                "{}.{}: a field is missing before it",
                l.c_name,
                f.name
            );
            end = f.end();
            max_align = max_align.max(f.align);
        }
        assert_eq!(
            align_up(end, max_align),
            std::mem::size_of::<T>(),
            "{}: a field is missing at the end",
            l.c_name
        );
        assert_eq!(std::mem::align_of::<T>(), max_align, "{}", l.c_name);
        let req = l.fields.iter().find(|f| f.name == l.required_through).expect("required field is listed");
        assert_eq!(l.min_size, req.end());
        assert!(l.min_size < std::mem::size_of::<T>(), "{}: the minimum leaves an optional tail", l.c_name);
    }

    #[test]
    fn layouts_match_the_compiler() {
        layout_matches_the_compiler::<envlight_config>();
        layout_matches_the_compiler::<envlight_frame>();
        layout_matches_the_compiler::<envlight_result>();
    }

    #[test]
    fn used_bytes_stop_at_the_last_whole_field() {
        let l = &<envlight_result as CallerSized>::LAYOUT;
        let full = std::mem::size_of::<envlight_result>();
        assert_eq!(l.used_bytes(full), full);
        assert_eq!(l.used_bytes(full + 1000), full, "unknown newer fields are ignored");
        assert_eq!(l.used_bytes(full - 1), full - 4, "a partial field is not used");
        assert_eq!(l.used_bytes(0), SIZE_FIELD);
    }

    #[test]
    fn reads_take_defaults_past_struct_size_and_writes_stop_at_it() {
        // A result of the minimum size inside a larger buffer: the bytes after it stay.
        let mut buf = [0xA5u8; std::mem::size_of::<envlight_result>() + 16];
        let min = <envlight_result as CallerSized>::LAYOUT.min_size;
        buf[..4].copy_from_slice(&(min as u32).to_ne_bytes());
        let out = unsafe { Output::new(buf.as_mut_ptr() as *mut envlight_result, "out") }.unwrap();
        let mut v: envlight_result = unsafe { std::mem::zeroed() };
        v.struct_size = 999;
        out.write(&v);
        assert_eq!(&buf[..4], &(min as u32).to_ne_bytes(), "struct_size is the caller's");
        assert!(buf[4..min].iter().all(|&b| b == 0));
        assert!(buf[min..].iter().all(|&b| b == 0xA5), "nothing written past struct_size");
        // Too small: an error naming the field and the macro, nothing written.
        buf[..4].copy_from_slice(&((min - 1) as u32).to_ne_bytes());
        let e = unsafe { Output::new(buf.as_mut_ptr() as *mut envlight_result, "out") }.err().unwrap();
        assert_eq!(e.status, crate::error::Status::InvalidArgument);
        assert!(e.message.contains("ENVLIGHT_RESULT_INIT") && e.message.contains("used_fallback"), "{e}");
        // A frame without `exposure`: the default (0, unknown) instead of the bytes after it.
        let mut fb = [0x7Fu8; std::mem::size_of::<envlight_frame>()];
        let upto = std::mem::offset_of!(envlight_frame, exposure);
        fb[..4].copy_from_slice(&(upto as u32).to_ne_bytes());
        let f = unsafe { read(fb.as_ptr() as *const envlight_frame, std::mem::zeroed(), "frame") }.unwrap();
        assert_eq!(f.exposure, 0.0);
        assert_eq!(f.encoding, 0x7F7F_7F7F, "fields within struct_size are the caller's");
    }
}
