//! The integration tests of `bottlegym-env`.
//!
//! One test binary for every file of `tests/` (each a module here): the integration tests
//! compile and link once, not once a file. `cargo test -p bottlegym-env --test integration
//! control::` runs one file's tests. A file of `tests/` that is not a module here is not compiled
//! at all; the test below refuses one, here and in `bottlegym-agents`.

mod arm;
mod bad_input;
mod common;
mod compliance;
mod control;
mod deposit;
mod fork_grasp;
mod peg_in_hole;
mod physics_analytic;
mod pick_up;
mod render;
mod robot;
mod servo;
mod stream;

/// Both crates whose tests are one binary (`autotests = false`): this one and
/// `bottlegym-agents`, its sibling in the workspace.
#[test]
fn every_file_of_tests_is_a_module_of_its_binary() {
    let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for dir in [here.join("tests"), here.join("../agents/tests")] {
        let main = std::fs::read_to_string(dir.join("main.rs")).unwrap();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            if path.extension().is_some_and(|e| e == "rs") && stem != "main" {
                assert!(
                    main.contains(&format!("\nmod {stem};")),
                    "{} is not a module of {}",
                    path.display(),
                    dir.join("main.rs").display()
                );
            }
        }
    }
}
