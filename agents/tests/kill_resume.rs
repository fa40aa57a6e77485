//! Crash safety: a reproduction killed with SIGKILL in the middle of its sweeps, five times at
//! random moments, and resumed, ends with sweep files byte-identical to an uninterrupted run.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};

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

/// Result rows written so far (complete lines after the header).
fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.matches('\n').count().saturating_sub(1))
}

#[test]
fn five_kills_and_a_resume_give_the_uninterrupted_bytes() {
    let base = std::env::temp_dir().join(format!("bottlegym-kill-{}", std::process::id()));
    let (whole, killed) = (base.join("whole"), base.join("killed"));
    let _ = std::fs::remove_dir_all(&base);
    assert!(reproduce(&whole).status().unwrap().success());
    let files = ["pick_up_sweep.csv", "peg_in_hole_sweep.csv"];
    let total = files.map(|f| rows(&whole.join(f)));

    // Each kill waits for a random number of new rows of the sweep that is running (Pick-Up's,
    // then Peg-in-Hole's once Pick-Up's is complete), then kills: a moment inside a sweep, never
    // before it started or after it ended. The seed is printed so a failure can be replayed.
    let seed: u64 = std::env::var("BOTTLEGYM_KILL_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos() as u64
        });
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    for kill in 0..5 {
        // The first three kills land in the Pick-Up sweep, the last two in Peg-in-Hole's.
        let f = usize::from(kill >= 3);
        let path = killed.join(files[f]);
        let before = rows(&path);
        assert!(
            before < total[f],
            "seed {seed}: kill {kill}: {} already complete",
            files[f]
        );
        let target = before + rng.random_range(1..=(total[f] - before).div_ceil(2));
        let mut child = reproduce(&killed).spawn().unwrap();
        let started = Instant::now();
        while rows(&path) < target {
            assert!(
                child.try_wait().unwrap().is_none(),
                "seed {seed}: kill {kill}: the run ended before {target} rows of {}",
                files[f]
            );
            assert!(
                started.elapsed() < Duration::from_secs(300),
                "seed {seed}: kill {kill}: no progress"
            );
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "seed {seed}: kill {kill}: the run had ended"
        );
        child.kill().unwrap(); // SIGKILL on Unix
        let _ = child.wait();
        let after = rows(&path);
        assert!(
            after < total[f],
            "seed {seed}: kill {kill} hit {} after its last row ({after} of {})",
            files[f],
            total[f]
        );
        if f == 1 {
            assert_eq!(rows(&killed.join(files[0])), total[0], "Pick-Up's sweep was complete");
        }
    }
    assert!(reproduce(&killed).status().unwrap().success());
    for file in files {
        let a = std::fs::read(whole.join(file)).unwrap();
        let b = std::fs::read(killed.join(file)).unwrap();
        assert!(a == b, "seed {seed}: {file} differs after the kills");
    }
    let _ = std::fs::remove_dir_all(&base);
}
