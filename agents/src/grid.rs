//! Sweep grids as a user names them: a scale's lattice (`"paper"`, `"quick"`, `"smoke"`) or a
//! `(min, max, step)` range per parameter, checked against the task's parameters.

use crate::input_error::InputError;
use crate::lattice::Lattice;
use crate::scale::Scale;
use crate::task::AnyTask;

/// A sweep grid as given (by the Python bindings, for one).
#[derive(Debug, Clone, PartialEq)]
pub enum GridSpec {
    /// A scale's name: `"paper"` (alias `"full"`), `"quick"` or `"smoke"`.
    Named(String),
    /// `(name, (min, max, step))` per parameter, SI units, in any order.
    Ranges(Vec<(String, (f64, f64, f64))>),
}

/// A grid that does not fit the task.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GridError {
    /// A name that is no scale.
    #[error(
        "grid {name:?} is not a grid: use \"paper\" (alias \"full\"), \"quick\", \"smoke\" or a dict \
         {{name: (min, max, step)}} over {parameters}"
    )]
    UnknownName {
        /// The name given.
        name: String,
        /// The task's parameters, comma-separated.
        parameters: String,
    },
    /// A range for a parameter the task does not have.
    #[error("grid has unknown parameter {name:?}: the {task} parameters are {parameters} (SI units)")]
    UnknownParameter {
        /// The parameter given.
        name: String,
        /// The task, e.g. `peg_in_hole`.
        task: &'static str,
        /// The task's parameters, comma-separated.
        parameters: String,
    },
    /// No range for one of the task's parameters.
    #[error("grid is missing parameter {name:?}: give every one of {parameters}")]
    MissingParameter {
        /// The parameter without a range.
        name: &'static str,
        /// The task's parameters, comma-separated.
        parameters: String,
    },
    /// Two ranges for one parameter.
    #[error("grid has parameter {name:?} twice: give one (min, max, step) per parameter")]
    DuplicateParameter {
        /// The parameter.
        name: String,
    },
    /// The ranges make no lattice.
    #[error("grid over {parameters}: {source}")]
    Lattice {
        /// The task's parameters, comma-separated.
        parameters: String,
        /// Why not.
        source: InputError,
    },
}

/// The scale a grid name stands for.
pub fn scale_of(name: &str) -> Option<Scale> {
    match name {
        "full" => Some(Scale::Full),
        _ => Scale::ALL.into_iter().find(|s| s.grid_name() == name),
    }
}

/// The lattice of `grid` for `task`, in the task's parameter order, and the repetitions that go
/// with it (the scale's; the paper's for ranges).
///
/// # Errors
/// [`GridError`] naming the grid name or parameter that does not fit, or the lattice's error.
pub fn lattice_of(task: &AnyTask, grid: &GridSpec) -> Result<(Lattice, u32), GridError> {
    let names = task.parameter_names();
    let parameters = || names.join(", ");
    let ranges = match grid {
        GridSpec::Named(name) => {
            return scale_of(name)
                .map(|s| task.lattice(s))
                .ok_or_else(|| GridError::UnknownName {
                    name: name.clone(),
                    parameters: parameters(),
                });
        }
        GridSpec::Ranges(ranges) => ranges,
    };
    if let Some((unknown, _)) = ranges.iter().find(|(k, _)| !names.contains(&k.as_str())) {
        return Err(GridError::UnknownParameter {
            name: unknown.clone(),
            task: task.name(),
            parameters: parameters(),
        });
    }
    let mut ordered = Vec::with_capacity(names.len());
    for name in names {
        let mut given = ranges.iter().filter(|(k, _)| k == name);
        let Some((_, range)) = given.next() else {
            return Err(GridError::MissingParameter {
                name,
                parameters: parameters(),
            });
        };
        if given.next().is_some() {
            return Err(GridError::DuplicateParameter {
                name: (*name).to_owned(),
            });
        }
        ordered.push(*range);
    }
    let lattice = Lattice::from_ranges(&ordered).map_err(|source| GridError::Lattice {
        parameters: parameters(),
        source,
    })?;
    let (_, paper_repetitions) = task.lattice(Scale::Full);
    Ok((lattice, paper_repetitions))
}

#[cfg(test)]
mod tests {
    use super::*;
    use bottlegym_env::Preset;

    fn peg_in_hole() -> AnyTask {
        AnyTask::from_toml("peg_in_hole", "", Preset::Paper).unwrap()
    }

    fn range(name: &str, r: (f64, f64, f64)) -> (String, (f64, f64, f64)) {
        (name.to_owned(), r)
    }

    #[test]
    fn ranges_in_any_order_make_the_tasks_lattice() {
        let task = peg_in_hole();
        let grid = GridSpec::Ranges(vec![
            range("phi_pih_rad", (-0.1, 0.1, 0.1)),
            range("x_pih_m", (-0.01, 0.01, 0.005)),
        ]);
        let (lattice, repetitions) = lattice_of(&task, &grid).unwrap();
        assert_eq!(lattice.shape(), &[5, 3]);
        assert_eq!(lattice.end(), &[0.01, 0.1]);
        assert_eq!(repetitions, task.lattice(Scale::Full).1);
        let (named, _) = lattice_of(&task, &GridSpec::Named("full".into())).unwrap();
        assert_eq!(named, task.lattice(Scale::Full).0);
    }

    #[test]
    fn grids_that_do_not_fit_are_named() {
        let task = peg_in_hole();
        let x = range("x_pih_m", (-0.01, 0.01, 0.01));
        let phi = range("phi_pih_rad", (-0.1, 0.1, 0.1));
        let err = |g: GridSpec| lattice_of(&task, &g).unwrap_err();
        assert!(matches!(
            err(GridSpec::Named("coarse".into())),
            GridError::UnknownName { .. }
        ));
        assert_eq!(
            err(GridSpec::Ranges(vec![x.clone()])).to_string(),
            "grid is missing parameter \"phi_pih_rad\": give every one of x_pih_m, phi_pih_rad"
        );
        let e = err(GridSpec::Ranges(vec![
            x.clone(),
            phi.clone(),
            range("z_m", (0.0, 1.0, 1.0)),
        ]));
        assert!(
            matches!(&e, GridError::UnknownParameter { name, .. } if name == "z_m"),
            "{e}"
        );
        let e = err(GridSpec::Ranges(vec![x.clone(), phi.clone(), x.clone()]));
        assert!(matches!(e, GridError::DuplicateParameter { .. }), "{e}");
        let e = err(GridSpec::Ranges(vec![range("x_pih_m", (0.01, -0.01, 0.01)), phi]));
        assert!(e.to_string().contains("max >= min"), "{e}");
    }
}
