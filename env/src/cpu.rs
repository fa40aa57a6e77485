//! The CPU features this build was compiled to use, checked against the running CPU.
//!
//! The workspace's `.cargo/config.toml` compiles for x86-64 with AVX2: rapier's contact solver
//! works on four lanes of `f64`, which without AVX are two SSE2 halves. That makes Pick-Up and
//! Peg-in-Hole 10-11 % faster and changes no result (fused multiply-add, which would, stays off;
//! `outcome_check` compares thousands of episodes bit for bit). Most x86-64 CPUs since 2013-2015
//! have AVX2, but not all (Pentium, Celeron and Atom parts until about 2020, some VMs and
//! emulators). On one without it the first AVX2 instruction would kill the process with SIGILL;
//! [`missing_features`] lets the CLI and the Python module refuse to start with a message
//! instead. It asks the CPU itself (`cpuid`): `is_x86_feature_detected!` answers from the
//! compile-time features once they are enabled, so it cannot tell. A CPU without even AVX may
//! still fail before the check, on the first VEX-encoded instruction.
//!
//! Build without AVX2 by setting `RUSTFLAGS` (any value, for instance
//! `RUSTFLAGS="-C target-cpu=x86-64"`), which replaces the configuration's flags.

/// The features this build was compiled to use that the running CPU lacks, as a message naming
/// them and the fix; `None` when the CPU has them all.
///
/// ```
/// // On the machine that built it, a build always runs.
/// assert_eq!(bottlegym_env::cpu::missing_features(), None);
/// ```
pub fn missing_features() -> Option<String> {
    let missing = compiled_features()
        .into_iter()
        .filter(|(_, present)| !present)
        .map(|(name, _)| name)
        .collect::<Vec<_>>();
    (!missing.is_empty()).then(|| {
        format!(
            "this build of bottlegym uses the CPU feature(s) {} (see .cargo/config.toml), which this \
             CPU lacks; rebuild with RUSTFLAGS=\"-C target-cpu=x86-64\" (results are the same)",
            missing.join(", ")
        )
    })
}

/// The features the build was compiled for, each with whether the CPU has it.
fn compiled_features() -> Vec<(&'static str, bool)> {
    vec![
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        ("avx2", cpu_has_avx2()),
    ]
}

/// Whether the CPU reports AVX2, asked with `cpuid` at run time.
#[cfg(target_arch = "x86_64")]
fn cpu_has_avx2() -> bool {
    raw_cpuid::CpuId::new()
        .get_extended_feature_info()
        .is_some_and(|f| f.has_avx2())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_build_knows_what_it_was_compiled_for() {
        // The workspace builds x86-64 with AVX2; other targets (or RUSTFLAGS) need nothing.
        let expected = cfg!(all(target_arch = "x86_64", target_feature = "avx2"));
        assert_eq!(super::compiled_features().iter().any(|(n, _)| *n == "avx2"), expected);
        assert_eq!(super::missing_features(), None);
    }

    #[cfg(all(target_arch = "x86_64", target_os = "linux"))]
    #[test]
    fn cpuid_agrees_with_the_kernel() {
        // The kernel's own reading of the CPU, independent of the check.
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap();
        let flags = cpuinfo.lines().find(|l| l.starts_with("flags")).unwrap();
        let kernel = flags.split_whitespace().any(|f| f == "avx2");
        assert_eq!(super::cpu_has_avx2(), kernel);
    }
}
