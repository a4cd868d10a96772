//! `encoder-edges/1`: raw encoder edge times of both shafts (CSV with metadata).
//!
//! What a pulse-timing TE system records: the time [s] of every rising edge of each shaft's
//! incremental encoder, counted from 0 at the once-per-revolution trigger. Rows of the two
//! shafts may interleave in any order; per shaft the edge numbers are consecutive from 0 and the
//! times strictly increasing. The reader is strict and names file, line, column and field in
//! every error; the writer emits the documented layout (rows merged by time), atomically.

use super::csvmeta::{self, CsvMeta};
use super::te_record::Source;
use super::FormatError;
use crate::limits;
use std::fmt::Write as _;
use std::path::Path;

pub const FORMAT: &str = "encoder-edges/1";

/// Edge times of both shafts with the rig metadata.
#[derive(Clone, Debug, PartialEq)]
pub struct EncoderEdges {
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    /// Encoder lines per revolution on the input (pinion) shaft.
    pub lines_input: u32,
    /// Encoder lines per revolution on the output (gear) shaft.
    pub lines_output: u32,
    /// Nominal pinion speed [Hz].
    pub pinion_speed_hz: f64,
    /// Pinion torque [N m].
    pub pinion_torque_nm: f64,
    pub source: Option<Source>,
    /// Identity of the encoder on the input shaft (e.g. `I`), for swap pairs.
    pub encoder_input: Option<String>,
    /// Identity of the encoder on the output shaft.
    pub encoder_output: Option<String>,
    /// Unknown metadata keys, kept in order.
    pub extra: Vec<(String, String)>,
    /// Input-shaft edge times [s]; element k is edge k.
    pub input_s: Vec<f64>,
    /// Output-shaft edge times [s]; element k is edge k.
    pub output_s: Vec<f64>,
}

const KNOWN: [&str; 11] = [
    "format",
    "pinion_teeth",
    "gear_teeth",
    "lines_per_rev",
    "lines_per_rev_input",
    "lines_per_rev_output",
    "pinion_speed_hz",
    "pinion_torque_nm",
    "source",
    "encoder_input",
    "encoder_output",
];

impl EncoderEdges {
    /// Gear ratio R = z_gear / z_pinion.
    pub fn ratio(&self) -> f64 {
        self.gear_teeth as f64 / self.pinion_teeth as f64
    }

    /// Read and validate a file.
    pub fn read(path: &Path) -> Result<EncoderEdges, FormatError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FormatError::new(path, 0, format!("cannot read file: {e}")))?;
        Self::parse(path, &text)
    }

    /// Parse from text (`path` is used in messages only).
    pub fn parse(path: &Path, text: &str) -> Result<EncoderEdges, FormatError> {
        let (meta, rows) = csvmeta::split(path, text)?;
        csvmeta::check_format(path, &meta, FORMAT)?;
        csvmeta::check_columns(path, &meta, &["shaft", "edge", "time_s"])?;
        let pinion_teeth = meta.require_u32(path, "pinion_teeth")?;
        let gear_teeth = meta.require_u32(path, "gear_teeth")?;
        let (lines_input, lines_output) = lines(path, &meta)?;
        let pinion_speed_hz = meta.require_f64(path, "pinion_speed_hz")?;
        let pinion_torque_nm = meta.require_f64(path, "pinion_torque_nm")?;
        if pinion_speed_hz <= 0.0 {
            let l = meta.require(path, "pinion_speed_hz")?.line;
            return Err(FormatError::new(
                path,
                l,
                "metadata `pinion_speed_hz` must be > 0: edges come from a turning shaft, and the \
                 declared lines per revolution are checked against the edge rate at this speed",
            ));
        }
        super::te_record::check_meta_ranges(
            path,
            &meta,
            pinion_teeth,
            gear_teeth,
            pinion_speed_hz,
            pinion_torque_nm,
        )?;
        for (k, v) in [
            ("lines_per_rev_input", lines_input),
            ("lines_per_rev_output", lines_output),
        ] {
            if v > limits::MAX_LINES_PER_REV {
                let key = if meta.get("lines_per_rev").is_some() {
                    "lines_per_rev"
                } else {
                    k
                };
                return Err(FormatError::new(
                    path,
                    meta.get(key).map_or(0, |e| e.line),
                    format!(
                        "metadata `{key}`: {v} lines exceed the limit {}",
                        limits::MAX_LINES_PER_REV
                    ),
                ));
            }
        }
        // Bound the file before the edge vectors are allocated.
        if rows.len() > 2 * limits::MAX_EDGES {
            return Err(FormatError::new(
                path,
                meta.header_line,
                format!(
                    "{} data rows exceed the limit of {} edges per shaft (docs/SIGNAL.md, Limits)",
                    rows.len(),
                    limits::MAX_EDGES
                ),
            ));
        }
        let source = match meta.get("source") {
            None => None,
            Some(e) => Some(match e.value.as_str() {
                "measured" => Source::Measured,
                "simulated" => Source::Simulated,
                v => {
                    return Err(FormatError::new(
                        path,
                        e.line,
                        format!(
                            "metadata `source` must be `measured` or `simulated`, found \"{v}\""
                        ),
                    ))
                }
            }),
        };
        let name = |key: &str| -> Result<Option<String>, FormatError> {
            match meta.get(key) {
                None => Ok(None),
                Some(e) if e.value.is_empty() || e.value.contains(',') => Err(FormatError::new(
                    path,
                    e.line,
                    format!(
                        "metadata `{key}`: expected an encoder name such as `I`, found \"{}\"",
                        e.value
                    ),
                )),
                Some(e) => Ok(Some(e.value.clone())),
            }
        };
        let encoder_input = name("encoder_input")?;
        let encoder_output = name("encoder_output")?;
        let extra = meta
            .entries
            .iter()
            .filter(|e| !KNOWN.contains(&e.key.as_str()))
            .map(|e| (e.key.clone(), e.value.clone()))
            .collect();

        let mut input_s: Vec<f64> = Vec::with_capacity(rows.len() / 2 + 1);
        let mut output_s: Vec<f64> = Vec::with_capacity(rows.len() / 2 + 1);
        for &(ln, line) in &rows {
            let mut cells = line.split(',');
            let (Some(s), Some(e), Some(t), None) =
                (cells.next(), cells.next(), cells.next(), cells.next())
            else {
                return Err(FormatError::new(
                    path,
                    ln,
                    format!("expected 3 cells `shaft,edge,time_s`, found \"{line}\""),
                ));
            };
            let e_col = s.len() + 2;
            let t_col = e_col + e.len() + 1;
            let (times, shaft) = match s.trim() {
                "input" => (&mut input_s, "input"),
                "output" => (&mut output_s, "output"),
                other => {
                    return Err(FormatError::new(
                        path,
                        ln,
                        format!("shaft: expected `input` or `output`, found \"{other}\""),
                    )
                    .at(1))
                }
            };
            let edge: usize = e.trim().parse().map_err(|_| {
                FormatError::new(
                    path,
                    ln,
                    format!(
                        "edge: expected a non-negative integer, found \"{}\"",
                        e.trim()
                    ),
                )
                .at(e_col)
            })?;
            if edge != times.len() {
                return Err(FormatError::new(
                    path,
                    ln,
                    format!(
                        "edge: {shaft} edges must be consecutive from 0; expected {}, found {edge}",
                        times.len()
                    ),
                )
                .at(e_col));
            }
            let tc = t.trim();
            let time: f64 = match tc.parse::<f64>() {
                Ok(v) if v.is_finite() => v,
                _ => {
                    return Err(FormatError::new(
                        path,
                        ln,
                        format!("time_s: expected a finite number of seconds, found \"{tc}\""),
                    )
                    .at(t_col))
                }
            };
            if let Some(&prev) = times.last() {
                if time <= prev {
                    return Err(FormatError::new(
                        path,
                        ln,
                        format!(
                            "time_s: {shaft} edge times must be strictly increasing: {time} s after {prev} s"
                        ),
                    )
                    .at(t_col));
                }
            }
            // A missed or doubled pulse shifts every later angle by a line pitch (one missed
            // pulse in 3600 lines: 360 arcsec steps, RMS 3.3 -> 104 arcsec on v6): compare each
            // interval with the one before it (speed changes by far less between two edges).
            if let [.., a, b] = times[..] {
                let (before, now) = (b - a, time - b);
                let r = limits::PULSE_INTERVAL_RATIO;
                if now > r * before || now * r < before {
                    let what = if now > before {
                        format!("about {:.0} pulse(s) missing", (now / before).round() - 1.0)
                    } else {
                        "an extra (doubled) pulse".to_string()
                    };
                    return Err(FormatError::new(
                        path,
                        ln,
                        format!(
                            "time_s: {shaft} edge {edge} comes {now:.4e} s after the previous \
                             one, {ratio:.2}x the interval before it ({before:.4e} s): {what}; \
                             repair the record or cut it before this edge",
                            ratio = now / before
                        ),
                    )
                    .at(t_col));
                }
            }
            times.push(time);
        }
        for (v, shaft) in [(&input_s, "input"), (&output_s, "output")] {
            if v.len() < 8 {
                return Err(FormatError::new(
                    path,
                    meta.header_line,
                    format!(
                        "at least 8 edges per shaft are needed, found {} for the {shaft} shaft",
                        v.len()
                    ),
                ));
            }
        }
        let edges = EncoderEdges {
            pinion_teeth,
            gear_teeth,
            lines_input,
            lines_output,
            pinion_speed_hz,
            pinion_torque_nm,
            source,
            encoder_input,
            encoder_output,
            extra,
            input_s,
            output_s,
        };
        check_lines_against_rate(path, &meta, &edges)?;
        Ok(edges)
    }

    /// Render as `encoder-edges/1` text; rows of both shafts merged by time (input first on
    /// ties), times with 10 decimals (0.1 ns).
    pub fn to_text(&self) -> String {
        let mut s = String::with_capacity(32 * (self.input_s.len() + self.output_s.len()) + 512);
        let _ = writeln!(s, "# format = {FORMAT}");
        let _ = writeln!(s, "# pinion_teeth = {}", self.pinion_teeth);
        let _ = writeln!(s, "# gear_teeth = {}", self.gear_teeth);
        if self.lines_input == self.lines_output {
            let _ = writeln!(s, "# lines_per_rev = {}", self.lines_input);
        } else {
            let _ = writeln!(s, "# lines_per_rev_input = {}", self.lines_input);
            let _ = writeln!(s, "# lines_per_rev_output = {}", self.lines_output);
        }
        let _ = writeln!(s, "# pinion_speed_hz = {}", self.pinion_speed_hz);
        let _ = writeln!(s, "# pinion_torque_nm = {}", self.pinion_torque_nm);
        if let Some(src) = self.source {
            let _ = writeln!(s, "# source = {}", src.as_str());
        }
        if let Some(e) = &self.encoder_input {
            let _ = writeln!(s, "# encoder_input = {e}");
        }
        if let Some(e) = &self.encoder_output {
            let _ = writeln!(s, "# encoder_output = {e}");
        }
        for (k, v) in &self.extra {
            let _ = writeln!(s, "# {k} = {v}");
        }
        s.push_str("shaft,edge,time_s\n");
        let (a, b) = (&self.input_s, &self.output_s);
        let (mut i, mut j) = (0, 0);
        while i < a.len() || j < b.len() {
            if j >= b.len() || (i < a.len() && a[i] <= b[j]) {
                let _ = writeln!(s, "input,{i},{:.10}", a[i]);
                i += 1;
            } else {
                let _ = writeln!(s, "output,{j},{:.10}", b[j]);
                j += 1;
            }
        }
        s
    }

    /// Write atomically.
    pub fn write(&self, path: &Path) -> Result<(), crate::fsio::WriteError> {
        crate::fsio::write_file(path, self.to_text().as_bytes())
    }
}

/// Declared lines per revolution against the data: each shaft's mean edge rate over its speed
/// (the declared pinion speed; the gear turns at z_pinion / z_gear of it) gives the lines the
/// edges imply. A wrong `lines_per_rev` scales every angle and the whole TE; refuse it.
fn check_lines_against_rate(
    path: &Path,
    meta: &CsvMeta,
    e: &EncoderEdges,
) -> Result<(), FormatError> {
    let gear_hz = e.pinion_speed_hz * e.pinion_teeth as f64 / e.gear_teeth as f64;
    for (shaft, times, declared, hz, key) in [
        (
            "input",
            &e.input_s,
            e.lines_input,
            e.pinion_speed_hz,
            "lines_per_rev_input",
        ),
        (
            "output",
            &e.output_s,
            e.lines_output,
            gear_hz,
            "lines_per_rev_output",
        ),
    ] {
        let n = times.len();
        let span = times[n - 1] - times[0];
        let rate = (n - 1) as f64 / span;
        let implied = rate / hz;
        if (implied / declared as f64 - 1.0).abs() <= limits::LINES_RATE_TOLERANCE {
            continue;
        }
        let key = if meta.get("lines_per_rev").is_some() {
            "lines_per_rev"
        } else {
            key
        };
        return Err(FormatError::new(
            path,
            meta.get(key).map_or(0, |m| m.line),
            format!(
                "metadata `{key}` = {declared} disagrees with the data: the {shaft} shaft's {n} edges \
                 in {span:.6} s ({rate:.1} edges/s) at {hz:.6} Hz (pinion_speed_hz = {} with {}:{} \
                 teeth) imply {implied:.1} lines per revolution (tolerance {:.0} %); check `{key}` \
                 and `pinion_speed_hz`",
                e.pinion_speed_hz,
                e.pinion_teeth,
                e.gear_teeth,
                100.0 * limits::LINES_RATE_TOLERANCE
            ),
        ));
    }
    Ok(())
}

/// `lines_per_rev` for both encoders, or `lines_per_rev_input` and `lines_per_rev_output`.
fn lines(path: &Path, meta: &CsvMeta) -> Result<(u32, u32), FormatError> {
    let both = meta.optional_u32(path, "lines_per_rev")?;
    let li = meta.optional_u32(path, "lines_per_rev_input")?;
    let lo = meta.optional_u32(path, "lines_per_rev_output")?;
    match (both, li, lo) {
        (Some(n), None, None) => Ok((n, n)),
        (None, Some(i), Some(o)) => Ok((i, o)),
        (Some(_), _, _) => {
            let l = meta.get("lines_per_rev").map(|e| e.line).unwrap_or(0);
            Err(FormatError::new(
                path,
                l,
                "give either `lines_per_rev` or both `lines_per_rev_input` and `lines_per_rev_output`, not both forms",
            ))
        }
        (None, None, None) => Err(FormatError::new(
            path,
            0,
            "missing required metadata key `lines_per_rev` (or `lines_per_rev_input` and `lines_per_rev_output`)",
        )),
        (None, i, _) => {
            let (have, miss) = if i.is_some() {
                ("lines_per_rev_input", "lines_per_rev_output")
            } else {
                ("lines_per_rev_output", "lines_per_rev_input")
            };
            let l = meta.get(have).map(|e| e.line).unwrap_or(0);
            Err(FormatError::new(
                path,
                l,
                format!("`{have}` is given but `{miss}` is missing"),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> String {
        sample_with(0.0038)
    }

    /// 100 lines on the input at 4 Hz (400 edges/s); the output step sets its line count:
    /// 0.0038 s is 100.7 lines on the 32:49 gear (2.61 Hz).
    fn sample_with(output_step_s: f64) -> String {
        let mut s = String::from(
            "# format = encoder-edges/1\n# pinion_teeth = 32\n# gear_teeth = 49\n# lines_per_rev = 100\n# pinion_speed_hz = 4\n# pinion_torque_nm = 40\n# encoder_input = I\n# encoder_output = II\n# rig = test\nshaft,edge,time_s\n",
        );
        for k in 0..10 {
            s.push_str(&format!("input,{k},{:.10}\n", k as f64 * 0.0025));
            s.push_str(&format!(
                "output,{k},{:.10}\n",
                0.001 + k as f64 * output_step_s
            ));
        }
        s
    }

    #[test]
    fn parses_interleaved_rows_and_round_trips() {
        let e = EncoderEdges::parse(Path::new("e.csv"), &sample()).unwrap();
        assert_eq!((e.lines_input, e.lines_output), (100, 100));
        assert_eq!(e.input_s.len(), 10);
        assert!((e.output_s[3] - 0.0124).abs() < 1e-15);
        assert_eq!(e.encoder_output.as_deref(), Some("II"));
        assert_eq!(e.extra, vec![("rig".to_string(), "test".to_string())]);
        let again = EncoderEdges::parse(Path::new("f.csv"), &e.to_text()).unwrap();
        assert_eq!(again, e);
    }

    #[test]
    fn separate_line_counts() {
        // 150 lines on the 2.612 Hz gear: 391.8 edges/s.
        let t = sample_with(1.0 / 391.8367).replace(
            "# lines_per_rev = 100\n",
            "# lines_per_rev_input = 100\n# lines_per_rev_output = 150\n",
        );
        let e = EncoderEdges::parse(Path::new("e.csv"), &t).unwrap();
        assert_eq!((e.lines_input, e.lines_output), (100, 150));
        assert!(e.to_text().contains("# lines_per_rev_output = 150"));
        let half = sample().replace("# lines_per_rev = 100\n", "# lines_per_rev_input = 100\n");
        let err = EncoderEdges::parse(Path::new("e.csv"), &half).unwrap_err();
        assert!(err.message.contains("lines_per_rev_output"), "{err}");
    }

    #[test]
    fn errors_name_line_column_and_field() {
        // Row "output,2,..." is on line 16 (10 header lines, rows from line 11).
        let gap = sample().replace("output,2,", "output,3,");
        let e = EncoderEdges::parse(Path::new("e.csv"), &gap).unwrap_err();
        assert_eq!((e.line, e.column), (16, Some(8)));
        assert!(e.to_string().starts_with("e.csv:16:8: edge:"), "{e}");
        let back = sample().replace("input,4,0.0100000000", "input,4,0.0040000000");
        let e = EncoderEdges::parse(Path::new("e.csv"), &back).unwrap_err();
        assert_eq!((e.line, e.column), (19, Some(9)));
        assert!(e.message.contains("strictly increasing"), "{e}");
        let bad = sample().replace("input,1,", "inptu,1,");
        let e = EncoderEdges::parse(Path::new("e.csv"), &bad).unwrap_err();
        assert_eq!((e.line, e.column), (13, Some(1)));
        let nan = sample().replace("input,5,0.0125000000", "input,5,NaN");
        let e = EncoderEdges::parse(Path::new("e.csv"), &nan).unwrap_err();
        assert!(e.message.starts_with("time_s"), "{e}");
        let nolines = sample().replace("# lines_per_rev = 100\n", "");
        let e = EncoderEdges::parse(Path::new("e.csv"), &nolines).unwrap_err();
        assert!(e.message.contains("lines_per_rev"), "{e}");
        let cols = sample().replace("shaft,edge,time_s", "shaft,edge,time");
        let e = EncoderEdges::parse(Path::new("e.csv"), &cols).unwrap_err();
        assert_eq!(e.line, 10);
    }

    /// Issue 21: declared lines are checked against the edge rate (input at the pinion speed,
    /// output at z1/z2 of it), naming the key, the declared and the implied count.
    #[test]
    fn declared_lines_must_match_the_edge_rate() {
        for (declared, line) in [(1, 4), (36, 4), (102, 4)] {
            let t = sample().replace(
                "# lines_per_rev = 100\n",
                &format!("# lines_per_rev = {declared}\n"),
            );
            let e = EncoderEdges::parse(Path::new("e.csv"), &t).unwrap_err();
            assert_eq!(e.line, line, "{e}");
            assert!(
                e.message.starts_with(&format!(
                    "metadata `lines_per_rev` = {declared} disagrees with the data"
                )) && e.message.contains("imply 100.0 lines per revolution"),
                "{e}"
            );
        }
        // Within 1 % of the implied 100 (input) and 100.7 (output) is accepted; a gear 2 %
        // faster than its teeth allow is not.
        let t = sample().replace("# lines_per_rev = 100\n", "# lines_per_rev = 101\n");
        assert!(EncoderEdges::parse(Path::new("e.csv"), &t).is_ok());
        let fast = EncoderEdges::parse(Path::new("e.csv"), &sample_with(0.0038 / 1.02));
        let e = fast.unwrap_err();
        assert!(e.message.contains("the output shaft's 10 edges"), "{e}");
        let still = sample().replace("pinion_speed_hz = 4", "pinion_speed_hz = 0");
        let e = EncoderEdges::parse(Path::new("e.csv"), &still).unwrap_err();
        assert!(e.message.contains("must be > 0"), "{e}");
    }
}
