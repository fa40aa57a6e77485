//! The integration tests of `bottlegym-agents`.
//!
//! One test binary for every file of `tests/` (each a module here): the integration tests
//! compile and link once, not once a file. `cargo test -p bottlegym-agents --test integration
//! sweep::` runs one file's tests. A file of `tests/` that is not a module here is not compiled
//! at all; `bottlegym-env`'s integration tests refuse one (`every_file_of_tests_is_a_module_of_its_binary`).

mod cli;
mod kill_resume;
mod pinned_optima;
mod reproduce;
mod sweep;
