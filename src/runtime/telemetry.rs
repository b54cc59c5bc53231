//! ONNX Runtime's telemetry, switched off before ONNX Runtime can start it, without overriding the
//! host.
//!
//! ONNX Runtime 1.31's telemetry provider (`OneDsTelemetry`, `onnxruntime/core/platform/
//! telemetry_1ds.cc`) initialises when the process's first ORT environment is created: it writes a
//! device id and an event database under `$XDG_CACHE_HOME` or `~/.cache/Microsoft/DeveloperTools/
//! .onnxruntime/`, starts an uploader and queues a process-information event (process name, OS,
//! CPU, memory, device id). The C API's `DisableTelemetryEvents`, which `ort`'s
//! `with_telemetry(false)` calls, needs that environment, so it comes too late: the files exist and
//! the event is queued by then (measured: `HOME=<empty dir> envlight estimate` left `deviceid` and
//! `onnxruntime.db` behind). ONNX Runtime offers no API call that acts earlier: `Initialize` reads
//! only the process environment (`ORT_DISABLE_TELEMETRY`, its CI variables); the latch it sets is
//! internal. So the one switch is the environment variable `ORT_DISABLE_TELEMETRY=1`.
//!
//! The rule (header "PROCESS STATE", README):
//! * envlight sets `ORT_DISABLE_TELEMETRY=1` **once per process**, under the runtime's
//!   initialisation lock, when the first CNN estimator loads ONNX Runtime (before any candidate
//!   library is opened), and only if the variable is **not set at all**: a value the host set,
//!   `0` included, is the host's decision and is left alone;
//! * it still asks for `DisableTelemetryEvents` through `ort` afterwards (ONNX Runtime's switch for
//!   the ETW provider on Windows).
//!
//! The test is `tests/no_telemetry.rs`: a CNN estimate in a child process whose `HOME` is an empty
//! directory leaves it empty; a host's `0` stays `0`.
//!
//! Changing the environment is process-wide: it also turns telemetry off for any other ONNX
//! Runtime user in the process and is inherited by child processes. `setenv` is not safe against a
//! concurrent `getenv`/`setenv` on another thread in C (Rust's own readers take Rust's environment
//! lock; C readers do not); a host that touches its environment from other threads should set
//! `ORT_DISABLE_TELEMETRY` itself (to `1`, or `0` to keep ONNX Runtime's telemetry) before it starts
//! those threads, and envlight then never writes the environment.

use std::sync::atomic::{AtomicBool, Ordering};

/// The variable ONNX Runtime reads when its telemetry starts.
pub const DISABLE_VAR: &str = "ORT_DISABLE_TELEMETRY";

/// What [`disable_unless_set`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Switch {
    /// The variable was unset: envlight set it to `1`.
    SetByEnvlight,
    /// The host had set it (to any value): left alone.
    LeftToHost,
    /// Decided by an earlier call in this process (the rule is applied once).
    AlreadyDecided,
}

/// Applies the rule of the module docs, once per process. Called by the runtime loader under its
/// initialisation lock, before the first ORT library is opened.
pub fn disable_unless_set() -> Switch {
    static DECIDED: AtomicBool = AtomicBool::new(false);
    if DECIDED.swap(true, Ordering::SeqCst) {
        return Switch::AlreadyDecided;
    }
    if std::env::var_os(DISABLE_VAR).is_some() {
        return Switch::LeftToHost;
    }
    // SAFETY (of the process, not of memory in Rust): Rust's environment lock serialises this with
    // every Rust reader; C readers on other threads are the host's to order (module docs).
    std::env::set_var(DISABLE_VAR, "1");
    Switch::SetByEnvlight
}
