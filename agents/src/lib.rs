//! # bottlegym-agents
//!
//! Parameter sweeps, KDE estimators, the KDE grid-search agent, the online KDE learner with
//! action elimination ([`online_kde`], after Sørensen et al. 2016) and the `bottlegym` command
//! line, on top of the environments of `bottlegym-env`.

#![forbid(unsafe_code)]

pub mod chunks;
pub mod cli;
pub mod cli_table;
pub mod clips;
pub mod evaluate;
pub mod figures;
pub mod grid;
pub mod input_error;
pub mod kde;
pub mod kde_agent;
pub mod lattice;
pub mod online_kde;
pub mod paper;
pub mod pool;
pub mod report;
pub mod report_html;
pub mod reproduce;
pub mod run_report;
pub mod run_sets;
pub mod scale;
pub mod set_summary;
pub mod sweep;
pub mod sweep_error;
pub mod sweep_task;
pub mod targets;
pub mod task;
pub mod task_kind;
pub mod video;
