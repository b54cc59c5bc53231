//! ONNX Runtime's telemetry, switched off before ONNX Runtime can start it.
//!
//! ONNX Runtime 1.31's telemetry provider (`OneDsTelemetry`, `onnxruntime/core/platform/
//! telemetry_1ds.cc`) initialises when the process's first ORT environment is created: it writes a
//! device id and an event database under `$XDG_CACHE_HOME` or `~/.cache/Microsoft/DeveloperTools/
//! .onnxruntime/`, starts an uploader and queues a process-information event (process name, OS,
//! CPU, memory, device id). The C API's `DisableTelemetryEvents`, which `ort`'s
//! `with_telemetry(false)` calls, needs that environment, so it comes too late: the files exist and
//! the event is queued by then (measured: `HOME=<empty dir> envlight estimate` left
//! `deviceid` and `onnxruntime.db` behind). What stops it is the switch ONNX Runtime reads during
//! that initialisation, the process environment variable `ORT_DISABLE_TELEMETRY=1`.
//!
//! So envlight sets `ORT_DISABLE_TELEMETRY=1` itself, once, immediately before it creates the ORT
//! environment (under the runtime's initialisation lock), unless the variable already reads `1`;
//! and it still asks for `DisableTelemetryEvents` through `ort` afterwards, which is ONNX
//! Runtime's switch for the ETW provider on Windows. The test is `tests/no_telemetry.rs`: a CNN
//! estimate in a child process whose `HOME` is an empty directory leaves it empty.
//!
//! Changing the environment is process-wide: it also turns telemetry off for any other ONNX
//! Runtime user in the process and is inherited by child processes. `setenv` is not safe against
//! a concurrent `getenv` on another thread in C; a host that reads or writes its environment from
//! other threads while creating its first CNN estimator should set `ORT_DISABLE_TELEMETRY=1`
//! itself before it starts those threads, and envlight then leaves the environment untouched.

/// The variable ONNX Runtime reads when its telemetry starts.
pub const DISABLE_VAR: &str = "ORT_DISABLE_TELEMETRY";

/// Sets `ORT_DISABLE_TELEMETRY=1` unless it already is. Call before the first ORT environment.
pub(super) fn disable_before_environment() {
    if std::env::var_os(DISABLE_VAR).is_some_and(|v| v == "1") {
        return;
    }
    // Rust's own environment lock serialises this with every Rust reader; see the module docs for
    // C readers on other threads.
    std::env::set_var(DISABLE_VAR, "1");
}
