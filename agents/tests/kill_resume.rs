//! Crash safety: a reproduction killed with SIGKILL at random moments, five times, and resumed,
//! ends with sweep files byte-identical to an uninterrupted run.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

fn reproduce(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_bottlegym"));
    c.args([
        "reproduce",
        "--scale",
        "smoke",
        "--threads",
        "2",
        "--seed",
        "3",
        "--quiet",
        "--out",
    ])
    .arg(out)
    .stdout(Stdio::null())
    .stderr(Stdio::null());
    c
}

#[test]
fn five_kills_and_a_resume_give_the_uninterrupted_bytes() {
    let base = std::env::temp_dir().join(format!("bottlegym-kill-{}", std::process::id()));
    let (whole, killed) = (base.join("whole"), base.join("killed"));
    let _ = std::fs::remove_dir_all(&base);
    assert!(reproduce(&whole).status().unwrap().success());

    // Kill points spread over the run (milliseconds after start), fixed so the test is repeatable
    // in what it tries; where each kill lands depends on the machine.
    for delay_ms in [150u64, 400, 700, 1100, 1600] {
        let mut child = reproduce(&killed).spawn().unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill(); // SIGKILL on Unix; it may already have finished
        let _ = child.wait();
    }
    assert!(reproduce(&killed).status().unwrap().success());
    for file in ["pick_up_sweep.csv", "peg_in_hole_sweep.csv"] {
        let a = std::fs::read(whole.join(file)).unwrap();
        let b = std::fs::read(killed.join(file)).unwrap();
        assert!(a == b, "{file} differs after the kills");
    }
    let _ = std::fs::remove_dir_all(&base);
}
