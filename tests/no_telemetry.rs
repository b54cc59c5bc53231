//! A plugin writes no files and sends no telemetry: a CNN estimate in a fresh process whose
//! `HOME` (and, in a second run, `XDG_CACHE_HOME`) is an empty directory, started in an empty
//! working directory, leaves all of them empty (`src/runtime/telemetry.rs`).
//!
//! Each case runs in a child process (this test binary again, selected by an environment
//! variable), because ONNX Runtime's telemetry starts once per process. The child's environment
//! drops `ORT_DISABLE_TELEMETRY` and the CI variables with which ONNX Runtime turns telemetry off
//! by itself, so the test does not pass merely because it runs in CI. The control case creates the
//! ORT environment the way envlight used to (through `ort` with `with_telemetry(false)` only) and
//! must leave files behind: that is what makes the other cases able to fail. Two more children
//! check the rule of `src/runtime/telemetry.rs` itself: envlight sets the variable once when it
//! is unset, and leaves a host's value (`0` here) alone.
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

const CHILD: &str = "ENVLIGHT_TELEMETRY_TEST_CHILD";

/// Variables with which ONNX Runtime 1.31 suppresses telemetry on its own
/// (`onnxruntime/core/platform/telemetry_environment.h`) or that envlight sets.
const SUPPRESSING: &[&str] = &[
    "ORT_DISABLE_TELEMETRY",
    "ORT_TELEMETRY_DISABLED",
    "ORT_RUNNING_UNIT_TESTS",
    "CI",
    "TF_BUILD",
    "GITHUB_ACTIONS",
    "GITLAB_CI",
    "CIRCLECI",
    "TRAVIS",
    "JENKINS_URL",
    "CODEBUILD_BUILD_ID",
    "BUILDKITE",
    "TEAMCITY_VERSION",
    "APPVEYOR",
    "BITBUCKET_BUILD_NUMBER",
    "SYSTEM_TEAMFOUNDATIONCOLLECTIONURI",
];

fn empty_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("envlight-telemetry-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every path under `dir` (recursively).
fn contents(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        out.push(e.path());
        if e.path().is_dir() {
            out.extend(contents(&e.path()));
        }
    }
    out
}

/// Runs `mode` in a child; returns the paths it left in (HOME, XDG_CACHE_HOME, working dir).
fn run_child(mode: &str, with_xdg: bool) -> Vec<PathBuf> {
    run_child_with(mode, with_xdg, &[])
}

fn run_child_with(mode: &str, with_xdg: bool, env: &[(&str, &str)]) -> Vec<PathBuf> {
    let (home, xdg, cwd) = (
        empty_dir(&format!("{mode}-home")),
        empty_dir(&format!("{mode}-xdg")),
        empty_dir(&format!("{mode}-cwd")),
    );
    let mut cmd = Command::new(std::env::current_exe().unwrap());
    cmd.args(["--exact", "child_entry", "--nocapture", "--test-threads=1"])
        .env(CHILD, mode)
        .env("HOME", &home)
        .env_remove("XDG_CACHE_HOME")
        .current_dir(&cwd);
    if with_xdg {
        cmd.env("XDG_CACHE_HOME", &xdg);
    }
    for v in SUPPRESSING {
        cmd.env_remove(v);
    }
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    let log = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "child {mode} failed:\n{log}");
    assert!(log.contains("CHILD DONE"), "child {mode} did not run its case:\n{log}");
    let left: Vec<PathBuf> = [&home, &xdg, &cwd].iter().flat_map(|d| contents(d)).collect();
    for d in [home, xdg, cwd] {
        std::fs::remove_dir_all(d).unwrap();
    }
    left
}

#[test]
fn a_cnn_estimate_leaves_home_xdg_cache_and_the_working_directory_empty() {
    if std::env::var_os(CHILD).is_some() || !common::ort_available() {
        return;
    }
    for with_xdg in [false, true] {
        let left = run_child("envlight", with_xdg);
        assert!(left.is_empty(), "a CNN estimate wrote (XDG_CACHE_HOME set: {with_xdg}): {left:?}");
    }
    // The control: ort's with_telemetry(false) alone writes ONNX Runtime's telemetry files.
    let left = run_child("ort_only", false);
    assert!(
        left.iter().any(|p| p.ends_with("deviceid")),
        "the control wrote no telemetry files, so this test could not detect them: {left:?}"
    );
}

#[test]
fn the_switch_is_set_once_when_unset_and_a_hosts_value_is_left_alone() {
    if std::env::var_os(CHILD).is_some() {
        return;
    }
    assert!(run_child("rule_unset", false).is_empty());
    if !common::ort_available() {
        return;
    }
    // A host's 0 through the whole CNN path; ONNX Runtime's own test switch keeps its telemetry off
    // meanwhile, so that this test sends nothing either.
    let env = [("ORT_DISABLE_TELEMETRY", "0"), ("ORT_RUNNING_UNIT_TESTS", "1")];
    assert!(run_child_with("rule_host_zero", false, &env).is_empty());
}

/// The child's work (a no-op unless started by the tests above).
#[test]
fn child_entry() {
    let Some(mode) = std::env::var_os(CHILD) else { return };
    match mode.to_str() {
        Some("envlight") => {
            use envlight::estimator::{Estimator, EstimatorConfig, Method};
            let est = Estimator::new(EstimatorConfig {
                method: Method::Cnn,
                fallback_to_classical: false,
                ..EstimatorConfig::default()
            })
            .expect("the CNN with the embedded model");
            let px: Vec<u8> = (0..256 * 192 * 4).map(|i| (i % 251) as u8).collect();
            let e = est
                .estimate(&envlight::frame::Frame::rgba_tight(&px, 256, 192).unwrap(), None, None)
                .unwrap();
            assert!(!e.used_fallback);
            assert_eq!(std::env::var("ORT_DISABLE_TELEMETRY").as_deref(), Ok("1"), "envlight set the switch");
        }
        Some("ort_only") => {
            let path = envlight::runtime::candidates(None, false).unwrap()[0].path.clone();
            let env =
                ort::init_from(&path).unwrap().with_name("control").with_telemetry(false).build().unwrap();
            drop(env);
        }
        Some("rule_unset") => {
            use envlight::runtime::telemetry::{disable_unless_set, Switch, DISABLE_VAR};
            assert_eq!(std::env::var_os(DISABLE_VAR), None);
            assert_eq!(disable_unless_set(), Switch::SetByEnvlight);
            assert_eq!(std::env::var(DISABLE_VAR).as_deref(), Ok("1"));
            std::env::remove_var(DISABLE_VAR);
            assert_eq!(disable_unless_set(), Switch::AlreadyDecided, "once per process");
            assert_eq!(std::env::var_os(DISABLE_VAR), None, "not set again");
        }
        Some("rule_host_zero") => {
            use envlight::runtime::telemetry::{disable_unless_set, Switch, DISABLE_VAR};
            envlight::runtime::runtime(None, false).expect("ONNX Runtime loads");
            assert_eq!(std::env::var(DISABLE_VAR).as_deref(), Ok("0"), "the loader left the host's value");
            assert_eq!(disable_unless_set(), Switch::AlreadyDecided, "the loader applied the rule");
        }
        other => panic!("unknown child mode {other:?}"),
    }
    println!("CHILD DONE");
}
