//! The process-wide budget of ONNX Runtime threads (`src/runtime/threads.rs`), counted where it
//! matters: the threads of this process (`/proc/self/task`) as CNN estimators that ask for many
//! threads are created and freed. One test in its own binary, so no other test's sessions count.
mod common;

use envlight::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use envlight::runtime::threads::{pool_threads_in_use, PROCESS_POOL_THREADS};

fn threads_now() -> usize {
    std::fs::read_dir("/proc/self/task").map(|d| d.count()).unwrap_or(0)
}

fn cnn(threads: usize) -> Estimator {
    Estimator::new(EstimatorConfig {
        method: Method::Cnn,
        model: ModelSource::File(common::fixture()),
        intra_op_threads: threads,
        fallback_to_classical: false,
        ..EstimatorConfig::default()
    })
    .expect("fixture CNN")
}

#[test]
#[cfg(target_os = "linux")]
fn all_estimators_of_a_process_share_one_thread_budget() {
    if !common::ort_available() {
        return;
    }
    // The runtime and its environment first, so that only session pools are counted below.
    let first = cnn(1);
    let base = threads_now();
    assert_eq!(pool_threads_in_use(), 0);
    // Three estimators asking for 40 threads each: 39 + 24 + 0 pool threads.
    let a = cnn(40);
    let after_a = threads_now();
    let b = cnn(40);
    let c = cnn(40);
    let after_c = threads_now();
    println!("threads: {base} with the runtime, {after_a} after one estimator of 40, {after_c} after three");
    assert_eq!(after_a - base, 39, "an estimator of n threads adds n - 1 pool threads");
    assert_eq!(pool_threads_in_use(), PROCESS_POOL_THREADS);
    assert_eq!(after_c - base, PROCESS_POOL_THREADS, "three estimators of 40 stay within the process budget");
    // Freeing one returns its threads to the budget, and the next estimator gets them.
    drop(a);
    assert_eq!(pool_threads_in_use(), PROCESS_POOL_THREADS - 39);
    let d = cnn(10);
    assert_eq!(pool_threads_in_use(), PROCESS_POOL_THREADS - 39 + 9);
    drop((b, c, d, first));
    assert_eq!(pool_threads_in_use(), 0);
}
