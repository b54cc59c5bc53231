//! One process-wide budget of ONNX Runtime threads.
//!
//! An estimator's `intra_op_threads` = n means that n threads work on one of its inferences: the
//! caller's own and n − 1 that ONNX Runtime's intra-op pool for that session creates (inter-op
//! execution is sequential, so there is no other pool). Per estimator n is bounded (1..=64,
//! [`crate::model::MAX_INTRA_OP_THREADS`]), but a host that creates many estimators would multiply
//! it (the audit made 1,261 threads with 20 of 64). So the pool threads of all live sessions of the
//! process together are bounded too, by [`PROCESS_POOL_THREADS`] = 63: the whole process gets at
//! most what one estimator at the maximum gets. A session created while the budget is short gets
//! the pool threads that are left (down to none: its caller's thread alone, which is the default
//! anyway); freeing the estimator returns them.
//!
//! Why a budget rather than ONNX Runtime's global thread pools (`CreateEnvWithGlobalThreadPools` +
//! `DisablePerSessionThreads`, `ort`'s `with_global_thread_pool`): the global pool's size is fixed
//! once, when the process's one ORT environment is created, so it would make the first CNN
//! estimator's `intra_op_threads` decide for every later one (and a default, single-threaded first
//! estimator would leave every other at one thread), or make envlight start threads nobody asked for.
//! The budget keeps `intra_op_threads` per estimator and starts no thread unless asked.

use std::sync::Mutex;

/// The most ONNX Runtime pool threads the sessions of one process hold together (module docs):
/// `MAX_INTRA_OP_THREADS - 1`, the pool of one estimator at the maximum.
pub const PROCESS_POOL_THREADS: usize = crate::model::MAX_INTRA_OP_THREADS - 1;

static IN_USE: Mutex<usize> = Mutex::new(0);

/// Pool threads granted to one session, returned to the budget on drop.
#[derive(Debug)]
pub struct ThreadGrant {
    pool_threads: usize,
}

impl ThreadGrant {
    /// What to give ONNX Runtime as the session's intra-op thread count: the caller's thread plus
    /// the granted pool threads.
    pub fn intra_op_threads(&self) -> usize {
        1 + self.pool_threads
    }
}

impl Drop for ThreadGrant {
    fn drop(&mut self) {
        let mut used = IN_USE.lock().unwrap_or_else(|e| e.into_inner());
        *used = used.saturating_sub(self.pool_threads);
    }
}

/// Grants a session `intra_op_threads` (≥ 1) as far as the process budget allows.
pub fn grant(intra_op_threads: usize) -> ThreadGrant {
    let mut used = IN_USE.lock().unwrap_or_else(|e| e.into_inner());
    let pool_threads = intra_op_threads.saturating_sub(1).min(PROCESS_POOL_THREADS.saturating_sub(*used));
    *used += pool_threads;
    ThreadGrant { pool_threads }
}

/// Pool threads held by the live sessions of this process.
pub fn pool_threads_in_use() -> usize {
    *IN_USE.lock().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grants_stop_at_the_budget_and_come_back() {
        // Other tests of this binary may hold grants; measure relative to what is free now.
        let single = grant(1);
        assert_eq!(single.intra_op_threads(), 1, "one thread never needs the budget");
        let free = PROCESS_POOL_THREADS - pool_threads_in_use();
        let a = grant(free + 1 + 10);
        assert_eq!(a.intra_op_threads(), free + 1, "capped at what is left");
        let b = grant(8);
        assert_eq!(b.intra_op_threads(), 1, "budget spent: the caller's thread alone");
        drop(a);
        let c = grant(5);
        assert_eq!(c.intra_op_threads(), 5, "freed threads come back");
    }
}
