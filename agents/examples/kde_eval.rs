//! JSON in, JSON out access to the KDE estimators, for cross-checks against independent
//! implementations (the pytest suite in `tests/kde/`).
//!
//! Reads one request object from stdin and writes one result object to stdout. The field `op`
//! picks the estimator:
//!
//! * `{"op": "product", "data": [[x, ...], ...], "weights": [...] | null, "bandwidth": [...],
//!   "points": [[...], ...]}` → `{"density": [...]}` (exact product-Gaussian KDE);
//! * `{"op": "lattice", "origin": [...], "step": [...], "shape": [...], "weights": [...],
//!   "bandwidth": [...]}` → `{"density": [...], "points": [[...], ...], "argmax": k}` (row-major);
//! * `{"op": "kde2d", "data": [[x, y], ...], "n": 256, "min_xy": [..], "max_xy": [..]}` → the
//!   fields of `Kde2d` (`density` flat, rows following x);
//! * `{"op": "kde2d_weighted", "data": ..., "weights": [...], "n": .., "min_xy": .., "max_xy": ..,
//!   "options": {"weighting": {"kind": "replicate", "trials": 5}, "lattice_step": [dx, dy]}}`
//!   → the fields of `WeightedKde2d`.
//!
//! Every reply also has `elapsed_s`, the time spent in the estimator (JSON parsing excluded).
//! On bad input it writes `{"error": "<message>"}` and exits with status 2.
//!
//! ```text
//! echo '{"op":"kde2d","data":[[0,0],[1,1],[0,1],[1,0.3]],"n":16,"min_xy":[-1,-1],"max_xy":[2,2]}' \
//!     | cargo run --release -p bottlegym-agents --example kde_eval
//! ```

use std::io::Read;
use std::process::ExitCode;
use std::time::Instant;

use bottlegym_agents::kde::{
    KdeError, ProductGaussianKde, WeightedKde2dOptions, kde2d, kde2d_weighted, lattice_density,
};
use bottlegym_agents::lattice::Lattice;
use serde::Deserialize;
use serde_json::{Value, json};

/// One request; see the crate docs above for the fields.
#[derive(Deserialize)]
#[serde(tag = "op", rename_all = "snake_case", deny_unknown_fields)]
enum Request {
    Product {
        data: Vec<Vec<f64>>,
        weights: Option<Vec<f64>>,
        bandwidth: Vec<f64>,
        points: Vec<Vec<f64>>,
    },
    Lattice {
        origin: Vec<f64>,
        step: Vec<f64>,
        shape: Vec<usize>,
        weights: Vec<f64>,
        bandwidth: Vec<f64>,
    },
    Kde2d {
        data: Vec<[f64; 2]>,
        n: usize,
        min_xy: [f64; 2],
        max_xy: [f64; 2],
    },
    Kde2dWeighted {
        data: Vec<[f64; 2]>,
        weights: Vec<f64>,
        n: usize,
        min_xy: [f64; 2],
        max_xy: [f64; 2],
        #[serde(default)]
        options: WeightedKde2dOptions,
    },
}

fn run(request: Request) -> Result<Value, KdeError> {
    Ok(match request {
        Request::Product {
            data,
            weights,
            bandwidth,
            points,
        } => {
            let kde = ProductGaussianKde::from_rows(&data, weights.as_deref(), &bandwidth)?;
            let density = points
                .iter()
                .map(|p| kde.evaluate(p))
                .collect::<Result<Vec<f64>, _>>()?;
            json!({ "density": density })
        }
        Request::Lattice {
            origin,
            step,
            shape,
            weights,
            bandwidth,
        } => {
            let lattice = Lattice::new(origin, step, shape)?;
            let density = lattice_density(&lattice, &weights, &bandwidth)?;
            let points: Vec<Vec<f64>> = (0..lattice.len()).map(|i| lattice.point(i)).collect();
            let argmax = lattice.argmax(&density)?;
            json!({ "density": density, "points": points, "argmax": argmax })
        }
        Request::Kde2d {
            data,
            n,
            min_xy,
            max_xy,
        } => serde_json::to_value(kde2d(&data, n, min_xy, max_xy)?).unwrap_or(Value::Null),
        Request::Kde2dWeighted {
            data,
            weights,
            n,
            min_xy,
            max_xy,
            options,
        } => serde_json::to_value(kde2d_weighted(&data, &weights, n, min_xy, max_xy, &options)?).unwrap_or(Value::Null),
    })
}

fn fail(message: String) -> ExitCode {
    println!("{}", json!({ "error": message }));
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let mut input = String::new();
    if let Err(e) = std::io::stdin().read_to_string(&mut input) {
        return fail(format!("could not read stdin: {e}"));
    }
    let request: Request = match serde_json::from_str(&input) {
        Ok(r) => r,
        Err(e) => return fail(format!("could not parse the request: {e}")),
    };
    let start = Instant::now();
    match run(request) {
        Ok(mut value) => {
            if let Value::Object(fields) = &mut value {
                fields.insert("elapsed_s".into(), json!(start.elapsed().as_secs_f64()));
            }
            println!("{value}");
            ExitCode::SUCCESS
        }
        Err(e) => fail(e.to_string()),
    }
}
