//! `te-record/1`: a transmission-error record vs pinion angle (CSV with `# key = value`
//! metadata). TE = (z_gear / z_pinion) theta_gear - theta_pinion in arcsec, referred to the
//! pinion, negative when the gear lags. See `docs/FORMATS.md`.

use super::csvmeta::{self, CsvMeta};
use super::FormatError;
use crate::limits;
use std::fmt::Write as _;
use std::path::Path;

pub const FORMAT: &str = "te-record/1";
/// Arcseconds per radian.
pub const ARCSEC_PER_RAD: f64 = 206_264.806_247_096_36;

/// Where a record came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    Measured,
    Simulated,
}

impl Source {
    pub fn as_str(self) -> &'static str {
        match self {
            Source::Measured => "measured",
            Source::Simulated => "simulated",
        }
    }
}

/// A TE record. Angles are uniformly spaced and strictly increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct TeRecord {
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    /// Pinion shaft speed [Hz]; 0 for a static (slow-roll) record.
    pub pinion_speed_hz: f64,
    /// Pinion torque [N m].
    pub pinion_torque_nm: f64,
    /// `None` when the file does not say.
    pub source: Option<Source>,
    /// Which encoder was on input/output, e.g. `I/II`.
    pub encoders: Option<String>,
    pub note: Option<String>,
    /// Unknown metadata keys, kept in order.
    pub extra: Vec<(String, String)>,
    /// Pinion angle [rad].
    pub pinion_angle_rad: Vec<f64>,
    /// TE [arcsec].
    pub te_arcsec: Vec<f64>,
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

impl TeRecord {
    /// Pinion revolutions in one basic mesh period (hunting-tooth period):
    /// z_gear / gcd(z_pinion, z_gear).
    pub fn basic_period_pinion_revs(&self) -> u32 {
        self.gear_teeth / gcd(self.pinion_teeth, self.gear_teeth).max(1)
    }
    /// Angle step [rad].
    pub fn step_rad(&self) -> f64 {
        if self.pinion_angle_rad.len() < 2 {
            return 0.0;
        }
        (self.pinion_angle_rad[self.pinion_angle_rad.len() - 1] - self.pinion_angle_rad[0])
            / (self.pinion_angle_rad.len() - 1) as f64
    }
    /// Samples per pinion revolution (rounded).
    pub fn samples_per_rev(&self) -> f64 {
        std::f64::consts::TAU / self.step_rad()
    }
    /// Number of whole basic mesh periods covered (samples counted as intervals of one step).
    pub fn whole_basic_periods(&self) -> usize {
        let span = self.step_rad() * self.pinion_angle_rad.len() as f64;
        let period = std::f64::consts::TAU * self.basic_period_pinion_revs() as f64;
        ((span / period) + 1e-6).floor() as usize
    }
    /// TE with its mean removed (a measured record's mean carries no information).
    pub fn te_demeaned(&self) -> Vec<f64> {
        let n = self.te_arcsec.len().max(1) as f64;
        let m = self.te_arcsec.iter().sum::<f64>() / n;
        self.te_arcsec.iter().map(|v| v - m).collect()
    }

    /// Read and validate a record. Returns the record and warnings (e.g. partial periods).
    pub fn read(path: &Path) -> Result<(TeRecord, Vec<String>), FormatError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FormatError::new(path, 0, format!("cannot read file: {e}")))?;
        Self::parse(path, &text)
    }

    /// Parse a record from text (`path` is used in messages only).
    pub fn parse(path: &Path, text: &str) -> Result<(TeRecord, Vec<String>), FormatError> {
        let (meta, rows) = csvmeta::split(path, text)?;
        csvmeta::check_format(path, &meta, FORMAT)?;
        csvmeta::check_columns(path, &meta, &["pinion_angle_rad", "te_arcsec"])?;
        let pinion_teeth = meta.require_u32(path, "pinion_teeth")?;
        let gear_teeth = meta.require_u32(path, "gear_teeth")?;
        let pinion_speed_hz = meta.require_f64(path, "pinion_speed_hz")?;
        let pinion_torque_nm = meta.require_f64(path, "pinion_torque_nm")?;
        if pinion_speed_hz < 0.0 {
            let l = meta.require(path, "pinion_speed_hz")?.line;
            return Err(FormatError::new(
                path,
                l,
                "pinion_speed_hz must be >= 0 (0 for a static record)",
            ));
        }
        check_meta_ranges(
            path,
            &meta,
            pinion_teeth,
            gear_teeth,
            pinion_speed_hz,
            pinion_torque_nm,
        )?;
        // Bound the record before anything is allocated for it.
        limits::check_record_samples("data rows", rows.len() as u128)
            .map_err(|m| FormatError::new(path, meta.header_line, m))?;
        let source = match meta.get("source") {
            None => None,
            Some(e) => Some(match e.value.as_str() {
                "measured" => Source::Measured,
                "simulated" => Source::Simulated,
                v => {
                    return Err(FormatError::new(
                        path,
                        e.line,
                        format!("source must be `measured` or `simulated`, found \"{v}\""),
                    ))
                }
            }),
        };
        let known = [
            "format",
            "pinion_teeth",
            "gear_teeth",
            "pinion_speed_hz",
            "pinion_torque_nm",
            "source",
            "encoders",
            "note",
        ];
        let extra = meta
            .entries
            .iter()
            .filter(|e| !known.contains(&e.key.as_str()))
            .map(|e| (e.key.clone(), e.value.clone()))
            .collect();
        let mut angle = Vec::with_capacity(rows.len());
        let mut te = Vec::with_capacity(rows.len());
        for &(ln, line) in &rows {
            let mut cells = line.split(',');
            let (Some(a), Some(t), None) = (cells.next(), cells.next(), cells.next()) else {
                return Err(FormatError::new(
                    path,
                    ln,
                    format!("expected 2 cells `pinion_angle_rad,te_arcsec`, found \"{line}\""),
                ));
            };
            let a_col = 1;
            let t_col = a.len() + 2;
            let a: f64 = parse_cell(path, ln, a_col, "pinion_angle_rad", a)?;
            let t: f64 = parse_cell(path, ln, t_col, "te_arcsec", t)?;
            if t.abs() > limits::MAX_TE_ARCSEC {
                return Err(FormatError::new(
                    path,
                    ln,
                    format!(
                        "te_arcsec: {t:e} arcsec is beyond any transmission error (|TE| <= {:.0} \
                         arcsec = 1 rad)",
                        limits::MAX_TE_ARCSEC
                    ),
                )
                .at(t_col));
            }
            if let Some(&prev) = angle.last() {
                if a <= prev {
                    return Err(FormatError::new(
                        path,
                        ln,
                        format!("pinion_angle_rad must be strictly increasing: {a} after {prev}"),
                    )
                    .at(a_col));
                }
            }
            angle.push(a);
            te.push(t);
        }
        let rec = TeRecord {
            pinion_teeth,
            gear_teeth,
            pinion_speed_hz,
            pinion_torque_nm,
            source,
            encoders: meta.get("encoders").map(|e| e.value.clone()),
            note: meta.get("note").map(|e| e.value.clone()),
            extra,
            pinion_angle_rad: angle,
            te_arcsec: te,
        };
        let warnings = validate_samples(path, &meta, &rows, &rec)?;
        Ok((rec, warnings))
    }

    /// Render as `te-record/1` text.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# format = {FORMAT}");
        let _ = writeln!(s, "# pinion_teeth = {}", self.pinion_teeth);
        let _ = writeln!(s, "# gear_teeth = {}", self.gear_teeth);
        let _ = writeln!(s, "# pinion_speed_hz = {}", self.pinion_speed_hz);
        let _ = writeln!(s, "# pinion_torque_nm = {}", self.pinion_torque_nm);
        if let Some(src) = self.source {
            let _ = writeln!(s, "# source = {}", src.as_str());
        }
        if let Some(e) = &self.encoders {
            let _ = writeln!(s, "# encoders = {e}");
        }
        if let Some(n) = &self.note {
            let _ = writeln!(s, "# note = {}", n.replace('\n', " "));
        }
        for (k, v) in &self.extra {
            let _ = writeln!(s, "# {k} = {v}");
        }
        s.push_str("pinion_angle_rad,te_arcsec\n");
        for (a, t) in self.pinion_angle_rad.iter().zip(&self.te_arcsec) {
            let _ = writeln!(s, "{a:.9},{t:.6}");
        }
        s
    }

    /// Write atomically.
    pub fn write(&self, path: &Path) -> Result<(), crate::fsio::WriteError> {
        crate::fsio::write_file(path, self.to_text().as_bytes())
    }
}

/// Teeth, speed and torque of a record or an edge file against `limits`, with the line of
/// the metadata key.
pub(crate) fn check_meta_ranges(
    path: &Path,
    meta: &CsvMeta,
    pinion_teeth: u32,
    gear_teeth: u32,
    pinion_speed_hz: f64,
    pinion_torque_nm: f64,
) -> Result<(), FormatError> {
    let line = |k: &str| meta.get(k).map_or(0, |e| e.line);
    for (k, z) in [("pinion_teeth", pinion_teeth), ("gear_teeth", gear_teeth)] {
        if z > limits::MAX_TEETH {
            return Err(FormatError::new(
                path,
                line(k),
                format!(
                    "metadata `{k}`: {z} teeth exceed the limit {}",
                    limits::MAX_TEETH
                ),
            ));
        }
    }
    limits::RECORD_SPEED_HZ
        .check(pinion_speed_hz)
        .map_err(|m| {
            FormatError::new(
                path,
                line("pinion_speed_hz"),
                format!("metadata `pinion_speed_hz`: {m}"),
            )
        })?;
    if pinion_torque_nm.abs() > limits::TORQUE_NM.max {
        return Err(FormatError::new(
            path,
            line("pinion_torque_nm"),
            format!(
                "metadata `pinion_torque_nm`: |{pinion_torque_nm}| N m exceeds {:e} N m",
                limits::TORQUE_NM.max
            ),
        ));
    }
    Ok(())
}

fn parse_cell(
    path: &Path,
    ln: usize,
    col: usize,
    name: &str,
    cell: &str,
) -> Result<f64, FormatError> {
    let c = cell.trim();
    match c.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(FormatError::new(
            path,
            ln,
            format!("{name}: NaN or infinite value \"{c}\" is not allowed"),
        )
        .at(col)),
        Err(_) => Err(FormatError::new(
            path,
            ln,
            format!("{name}: expected a number, found \"{c}\""),
        )
        .at(col)),
    }
}

fn validate_samples(
    path: &Path,
    meta: &CsvMeta,
    rows: &[(usize, &str)],
    rec: &TeRecord,
) -> Result<Vec<String>, FormatError> {
    let n = rec.pinion_angle_rad.len();
    let a = &rec.pinion_angle_rad;
    if n < 2 {
        return Err(FormatError::new(
            path,
            meta.header_line,
            format!("at least 2 data rows are needed, found {n}"),
        ));
    }
    let step = rec.step_rad();
    for i in 1..n {
        let d = a[i] - a[i - 1];
        // Uniform to 1e-6 relative of the step, allowing for the 9 printed decimals.
        let tol = 1e-6 * step.abs() + 2e-9;
        if (d - step).abs() > tol {
            return Err(FormatError::new(
                path,
                rows[i].0,
                format!("pinion_angle_rad is not uniformly spaced: step {d:e} rad here, {step:e} rad on average"),
            )
            .at(1));
        }
    }
    let tooth = std::f64::consts::TAU / rec.pinion_teeth as f64;
    if step * (n as f64) < 2.0 * tooth - 1e-9 {
        return Err(FormatError::new(
            path,
            meta.header_line,
            format!(
                "record covers {:.3} rad, less than 2 pinion teeth ({:.3} rad)",
                step * n as f64,
                2.0 * tooth
            ),
        ));
    }
    let mut warnings = Vec::new();
    let period = std::f64::consts::TAU * rec.basic_period_pinion_revs() as f64;
    let span = step * n as f64;
    let whole = rec.whole_basic_periods();
    if (span - whole as f64 * period).abs() > 0.5 * step {
        warnings.push(format!(
            "{}: record covers {:.4} basic mesh periods ({} pinion rev each); analysing the {} whole period(s)",
            path.display(),
            span / period,
            rec.basic_period_pinion_revs(),
            whole
        ));
    }
    Ok(warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize) -> String {
        let mut s = String::from("# format = te-record/1\n# pinion_teeth = 32\n# gear_teeth = 32\n# pinion_speed_hz = 4\n# pinion_torque_nm = 40\n# source = simulated\npinion_angle_rad,te_arcsec\n");
        let d = std::f64::consts::TAU / n as f64;
        for i in 0..n {
            s.push_str(&format!("{:.9},{:.6}\n", i as f64 * d, (i as f64).sin()));
        }
        s
    }

    #[test]
    fn round_trip_one_revolution() {
        let (r, w) = TeRecord::parse(Path::new("x.csv"), &sample(1024)).unwrap();
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(r.whole_basic_periods(), 1);
        let (r2, _) = TeRecord::parse(Path::new("y.csv"), &r.to_text()).unwrap();
        assert_eq!(r2.te_arcsec.len(), 1024);
        assert!((r2.te_arcsec[5] - r.te_arcsec[5]).abs() < 1e-6);
    }

    #[test]
    fn errors_name_line_and_field() {
        let bad = sample(1024).replace("0.006135923,", "0.0061x5923,");
        let e = TeRecord::parse(Path::new("x.csv"), &bad).unwrap_err();
        assert_eq!(e.line, 9);
        assert!(
            e.to_string()
                .starts_with("x.csv:9:1: pinion_angle_rad: expected a number"),
            "{e}"
        );
        let missing = sample(1024).replace("# gear_teeth = 32\n", "");
        let e = TeRecord::parse(Path::new("x.csv"), &missing).unwrap_err();
        assert!(e.message.contains("gear_teeth"));
        let nan = sample(1024).replace(",0.841471\n", ",NaN\n");
        let e = TeRecord::parse(Path::new("x.csv"), &nan).unwrap_err();
        assert!(e.message.contains("NaN"), "{e}");
    }

    /// Issue 21: a TE of 1e300 arcsec was read and reported as "RMS inf"; it is refused at
    /// its line and column.
    #[test]
    fn te_beyond_one_radian_is_refused_with_its_line() {
        let huge = sample(1024).replace(",0.841471\n", ",1e300\n");
        let e = TeRecord::parse(Path::new("x.csv"), &huge).unwrap_err();
        assert_eq!((e.line, e.column), (9, Some(13)), "{e}");
        assert!(e.message.starts_with("te_arcsec: 1e300 arcsec"), "{e}");
        // One radian is the bound: just inside is accepted.
        let big = sample(1024).replace(",0.841471\n", ",206264\n");
        assert!(TeRecord::parse(Path::new("x.csv"), &big).is_ok());
        let fast = sample(1024).replace("pinion_speed_hz = 4", "pinion_speed_hz = 1e308");
        let e = TeRecord::parse(Path::new("x.csv"), &fast).unwrap_err();
        assert!(e.message.contains("pinion_speed_hz") && e.line == 4, "{e}");
    }

    #[test]
    fn basic_period_for_32_49_is_49_revs() {
        let (mut r, _) = TeRecord::parse(Path::new("x.csv"), &sample(1024)).unwrap();
        r.gear_teeth = 49;
        assert_eq!(r.basic_period_pinion_revs(), 49);
    }
}
