//! Backstop before anything is written: every number of a [`RunResults`] must be finite.
//! serde_json writes NaN and inf as `null` and the f06/CSV as `NaN`/`inf`, so a non-finite
//! value that escaped the solver-side checks would otherwise reach the files silently.

use super::results::RunResults;
use serde_json::Value;

/// JSON paths (`subcases[0].extra.load_balance_relative`) of the non-finite numbers of
/// `results`, at most `limit` of them.
pub fn non_finite_paths(results: &RunResults, limit: usize) -> Vec<String> {
    let mut found = Vec::new();
    // Non-finite f64 serialise as null; legitimate absent values are skipped, not null.
    if let Ok(v) = serde_json::to_value(results) {
        walk(&v, &mut String::new(), &mut found, limit);
    }
    found
}

fn walk(v: &Value, path: &mut String, found: &mut Vec<String>, limit: usize) {
    if found.len() >= limit {
        return;
    }
    match v {
        Value::Null => found.push(path.clone()),
        Value::Number(n) if n.as_f64().is_some_and(|x| !x.is_finite()) => found.push(path.clone()),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                walk(x, path, found, limit);
                path.truncate(len);
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                walk(x, path, found, limit);
                path.truncate(len);
            }
        }
        _ => {}
    }
}
