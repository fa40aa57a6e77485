//! How a sweep's pending parameter sets are shared out as tasks on a cluster: the plan of
//! `executor="ray"`, made here so that Python only sends the chunks out (Ray is Python's).

use crate::sweep_error::{Result, SweepError};

/// The most sets one chunk holds: a task's fixed cost (a few milliseconds for Ray, plus building
/// its environment) is spread over at least this many episodes' sets, and no single chunk holds
/// up the end of a sweep.
pub const MAX_CHUNK: usize = 64;

/// The sizes, in the order they go out, of the chunks of a sweep of `sets` pending sets on a
/// cluster that runs `slots` tasks at once (its CPUs over each task's CPUs).
///
/// With `chunk_size`, chunks of that many sets (the last one what is left). Without it, guided
/// chunks: each takes `1 / (2 · slots)` of the sets still left, at least 1 and at most
/// [`MAX_CHUNK`]. The first chunks are large, so the tasks and their fixed cost stay few; the
/// last ones are small, so that the CPUs run out of work at nearly the same time rather than
/// one finishing a large last chunk while the others wait.
///
/// ```
/// use bottlegym_agents::chunks::chunk_sizes;
/// assert_eq!(chunk_sizes(10, 2.0, Some(3)).unwrap(), [3, 3, 3, 1]);
/// assert_eq!(chunk_sizes(8, 2.0, None).unwrap(), [2, 2, 1, 1, 1, 1]);
/// ```
///
/// # Errors
/// [`SweepError::InvalidArgument`] for `slots` not a finite number above 0, or `chunk_size` 0.
pub fn chunk_sizes(sets: usize, slots: f64, chunk_size: Option<usize>) -> Result<Vec<usize>> {
    if !(slots.is_finite() && slots > 0.0) {
        return Err(SweepError::InvalidArgument {
            field: "slots",
            value: slots.to_string(),
            expected: "must be a finite number > 0",
        });
    }
    if let Some(size) = chunk_size {
        if size == 0 {
            return Err(SweepError::InvalidArgument {
                field: "chunk_size",
                value: "0".into(),
                expected: "must be >= 1 (or None)",
            });
        }
        return Ok((0..sets).step_by(size).map(|start| size.min(sets - start)).collect());
    }
    let mut sizes = Vec::new();
    let mut left = sets;
    while left > 0 {
        // Chunk sizes are small whole numbers: the f64 quotient's ceiling is exact here.
        let share = (left as f64 / (2.0 * slots)).ceil() as usize;
        let size = share.clamp(1, MAX_CHUNK);
        sizes.push(size);
        left -= size;
    }
    Ok(sizes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chunks_cover_every_set_once_and_shrink_towards_the_end() {
        for sets in [0, 1, 7, 64, 598, 2223] {
            for slots in [0.5, 1.0, 2.0, 3.5, 16.0] {
                let sizes = chunk_sizes(sets, slots, None).unwrap();
                assert_eq!(sizes.iter().sum::<usize>(), sets);
                assert!(sizes.iter().all(|&s| (1..=MAX_CHUNK).contains(&s)));
                assert!(sizes.windows(2).all(|w| w[0] >= w[1]), "{sets} {slots}: {sizes:?}");
            }
        }
        assert_eq!(chunk_sizes(2223, 2.0, None).unwrap()[..30], [MAX_CHUNK; 30]);
        assert_eq!(chunk_sizes(6, 2.0, Some(3)).unwrap(), [3, 3]);
        assert!(chunk_sizes(0, 2.0, Some(3)).unwrap().is_empty());
    }

    #[test]
    fn what_would_never_end_is_refused() {
        for slots in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = chunk_sizes(4, slots, None).unwrap_err().to_string();
            assert!(err.contains("slots"), "{err}");
        }
        assert!(
            chunk_sizes(4, 2.0, Some(0))
                .unwrap_err()
                .to_string()
                .contains("chunk_size")
        );
    }
}
