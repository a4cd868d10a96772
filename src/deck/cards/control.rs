//! Solution control cards: PARAM, EIGRL, NLPARM.

use super::{locate, Located, Parsed};
use crate::deck::raw::{Fields, RawCard};
use crate::deck::write::{Value, WriteCard};
use crate::ids::SetId;

/// `PARAM`: a named parameter.
///
/// | field | 1 | 2 | 3 | 4 |
/// |---|---|---|---|---|
/// | | PARAM | N | V1 | V2 |
///
/// Recognised: `AUTOSPC` (YES/NO), `WTMASS` (real > 0), `COUPMASS` (integer; > 0 = coupled
/// mass). Others are kept as text with a warning (W1301) that they have no effect.
#[derive(Clone, Debug, PartialEq)]
pub enum Param {
    AutoSpc(bool),
    WtMass(f64),
    CoupMass(i64),
    Other { name: String, values: Vec<String> },
}

impl Param {
    pub fn name(&self) -> &str {
        match self {
            Param::AutoSpc(_) => "AUTOSPC",
            Param::WtMass(_) => "WTMASS",
            Param::CoupMass(_) => "COUPMASS",
            Param::Other { name, .. } => name,
        }
    }

    pub(crate) fn parse(raw: &RawCard<'_>) -> Parsed<Located<Param>> {
        let mut f = Fields::new(raw);
        let name = raw.get(2).to_ascii_uppercase();
        if name.is_empty() {
            f.push(raw.field_error("E1303", 2, "N", "parameter name is blank"));
            return Err(f.errors);
        }
        let p = match name.as_str() {
            "AUTOSPC" => {
                let v = f.keyword_or(3, "V1", &["YES", "NO"]);
                if v.is_none() && raw.is_blank(3) {
                    f.push(raw.field_error(
                        "E1303",
                        3,
                        "V1",
                        "required field is blank (YES or NO)",
                    ));
                }
                f.no_more(3);
                Param::AutoSpc(v.as_deref() != Some("NO"))
            }
            "WTMASS" => {
                let v = f.real(3, "V1");
                if v <= 0.0 && !f.has_errors() {
                    f.push(raw.field_error(
                        "E1305",
                        3,
                        "V1",
                        format!("WTMASS must be > 0, found {v}"),
                    ));
                }
                f.no_more(3);
                Param::WtMass(v)
            }
            "COUPMASS" => {
                let v = f.int(3, "V1");
                f.no_more(3);
                Param::CoupMass(v)
            }
            _ => {
                let last = raw.last_nonblank();
                Param::Other {
                    name: name.clone(),
                    values: (3..=last).map(|n| raw.get(n).to_string()).collect(),
                }
            }
        };
        if f.has_errors() {
            return Err(f.errors);
        }
        Ok(locate(raw, p, 4))
    }
}

impl WriteCard for Param {
    fn card_name(&self) -> &'static str {
        "PARAM"
    }
    fn values(&self) -> Vec<Value> {
        let mut v = vec![Value::Text(self.name().to_string())];
        match self {
            Param::AutoSpc(b) => v.push(Value::Text(if *b { "YES" } else { "NO" }.into())),
            Param::WtMass(x) => v.push((*x).into()),
            Param::CoupMass(i) => v.push(Value::Int(*i)),
            Param::Other { values, .. } => {
                v.extend(values.iter().map(|s| Value::Raw(s.clone())));
            }
        }
        v
    }
}

/// Eigenvector normalization of EIGRL.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EigNorm {
    /// Unit generalized mass (default).
    Mass,
    /// Largest component = 1.
    Max,
}

/// `EIGRL`: real eigenvalue extraction by Lanczos.
///
/// | field | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | 9 |
/// |---|---|---|---|---|---|---|---|---|---|
/// | | EIGRL | SID | V1 | V2 | ND | MSGLVL | MAXSET | SHFSCL | NORM |
///
/// V1, V2: frequency range [cycles per unit time]; ND: number of roots. NORM blank = MASS.
/// Refused: NORM = POINT, and the option=value continuation (ALPH, NUMS, Fi).
#[derive(Clone, Debug, PartialEq)]
pub struct Eigrl {
    pub sid: SetId,
    pub v1: Option<f64>,
    pub v2: Option<f64>,
    pub nd: Option<i64>,
    /// Diagnostic level (blank = 0).
    pub msglvl: i64,
    pub maxset: Option<i64>,
    /// Estimate of the first flexible mode's frequency.
    pub shfscl: Option<f64>,
    pub norm: EigNorm,
}

impl Eigrl {
    pub(crate) fn parse(raw: &RawCard<'_>) -> Parsed<Located<Eigrl>> {
        let mut f = Fields::new(raw);
        let sid = SetId(f.id(2, "SID"));
        let v1 = f.real_or(3, "V1");
        let v2 = f.real_or(4, "V2");
        let nd = f.int_or(5, "ND");
        if let Some(n) = nd {
            if n <= 0 {
                f.push(raw.field_error("E1305", 5, "ND", format!("ND must be > 0, found {n}")));
            }
        }
        if let (Some(a), Some(b)) = (v1, v2) {
            if b <= a {
                f.push(raw.field_error(
                    "E1305",
                    4,
                    "V2",
                    format!("V2 = {b} must be greater than V1 = {a}"),
                ));
            }
        }
        let msglvl = f.int_or(6, "MSGLVL").unwrap_or(0);
        let maxset = f.int_or(7, "MAXSET");
        let shfscl = f.real_or(8, "SHFSCL");
        let norm = match f.text_or(9, "NORM").as_deref() {
            None | Some("MASS") => EigNorm::Mass,
            Some("MAX") => EigNorm::Max,
            Some(other) => {
                f.unsupported(
                    9,
                    "NORM",
                    format!("NORM = {other} is not supported (MASS or MAX)"),
                );
                EigNorm::Mass
            }
        };
        if raw.last_nonblank() > 9 {
            f.unsupported(
                10,
                "option",
                "EIGRL continuation options (ALPH, NUMS, Fi) are not supported",
            );
        }
        if f.has_errors() {
            return Err(f.errors);
        }
        Ok(locate(
            raw,
            Eigrl {
                sid,
                v1,
                v2,
                nd,
                msglvl,
                maxset,
                shfscl,
                norm,
            },
            9,
        ))
    }
}

impl WriteCard for Eigrl {
    fn card_name(&self) -> &'static str {
        "EIGRL"
    }
    fn values(&self) -> Vec<Value> {
        vec![
            self.sid.0.into(),
            self.v1.into(),
            self.v2.into(),
            self.nd.into(),
            if self.msglvl == 0 {
                Value::Blank
            } else {
                Value::Int(self.msglvl)
            },
            self.maxset.into(),
            self.shfscl.into(),
            match self.norm {
                EigNorm::Mass => Value::Blank,
                EigNorm::Max => Value::Text("MAX".into()),
            },
        ]
    }
}

/// `NLPARM`: nonlinear static solution parameters (SOL 106).
///
/// | field | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | 9 |
/// |---|---|---|---|---|---|---|---|---|---|
/// | | NLPARM | ID | NINC | DT | KMETHOD | KSTEP | MAXITER | CONV | INTOUT |
/// | | | EPSU (10) | EPSP | EPSW | MAXDIV | MAXQN | MAXLS | FSTRESS | LSTOL (17) |
///
/// All fields are kept as given; QRG defaults (NINC 10, KMETHOD AUTO, KSTEP 5, MAXITER 25,
/// CONV PW, INTOUT NO, EPSU/EPSP/EPSW 0.01, MAXDIV 3, MAXQN = MAXITER, MAXLS 4, FSTRESS 0.2,
/// LSTOL 0.5) are applied by the solver. Refused: DT other than 0 (creep) and the third
/// continuation (MAXBIS, MAXR, RTOLB).
#[derive(Clone, Debug, PartialEq)]
pub struct Nlparm {
    pub id: SetId,
    pub ninc: Option<i64>,
    pub kmethod: Option<String>,
    pub kstep: Option<i64>,
    pub maxiter: Option<i64>,
    /// Convergence criteria letters (U, P, W), e.g. `PW`.
    pub conv: Option<String>,
    pub intout: Option<String>,
    pub epsu: Option<f64>,
    pub epsp: Option<f64>,
    pub epsw: Option<f64>,
    pub maxdiv: Option<i64>,
    pub maxqn: Option<i64>,
    pub maxls: Option<i64>,
    pub fstress: Option<f64>,
    pub lstol: Option<f64>,
}

/// Largest NLPARM NINC: each increment is solved and its state kept for the output.
pub const MAX_NINC: i64 = 10_000;
/// Largest NLPARM |MAXITER| (iterations per increment, each a factorization).
pub const MAX_NLPARM_ITER: i64 = 1_000;

impl Nlparm {
    pub(crate) fn parse(raw: &RawCard<'_>) -> Parsed<Located<Nlparm>> {
        let mut f = Fields::new(raw);
        let id = SetId(f.id(2, "ID"));
        let ninc = f.int_or(3, "NINC");
        if ninc.is_some_and(|n| n <= 0) {
            f.push(raw.field_error("E1305", 3, "NINC", "NINC must be > 0"));
        }
        if let Some(n) = ninc.filter(|n| *n > MAX_NINC) {
            // Every increment's state is kept for the output: NINC = 2^32 exhausted memory.
            f.push(raw.field_error(
                "E1305",
                3,
                "NINC",
                format!(
                    "NINC = {n} exceeds the limit {MAX_NINC} (each increment is solved and kept)"
                ),
            ));
        }
        if f.real_or(4, "DT").is_some_and(|d| d != 0.0) {
            f.unsupported(4, "DT", "NLPARM DT (creep time step) is not supported");
        }
        let kmethod = f.keyword_or(5, "KMETHOD", &["AUTO", "ITER", "SEMI", "FNT", "PFNT"]);
        let kstep = f.int_or(6, "KSTEP");
        let maxiter = f.int_or(7, "MAXITER");
        if let Some(n) = maxiter.filter(|n| n.abs() > MAX_NLPARM_ITER) {
            f.push(raw.field_error(
                "E1305",
                7,
                "MAXITER",
                format!("|MAXITER| = {} exceeds the limit {MAX_NLPARM_ITER} (one factorization per iteration)", n.abs()),
            ));
        }
        let conv = f.text_or(8, "CONV");
        if let Some(c) = &conv {
            if !c.chars().all(|ch| matches!(ch, 'U' | 'P' | 'W' | 'V')) {
                f.push(raw.field_error(
                    "E1305",
                    8,
                    "CONV",
                    format!("expected a combination of U, P, W (e.g. PW), found \"{c}\""),
                ));
            }
        }
        let intout = f.keyword_or(9, "INTOUT", &["YES", "NO", "ALL"]);
        let epsu = f.real_or(10, "EPSU");
        let epsp = f.real_or(11, "EPSP");
        let epsw = f.real_or(12, "EPSW");
        let maxdiv = f.int_or(13, "MAXDIV");
        let maxqn = f.int_or(14, "MAXQN");
        let maxls = f.int_or(15, "MAXLS");
        let fstress = f.real_or(16, "FSTRESS");
        let lstol = f.real_or(17, "LSTOL");
        if raw.last_nonblank() > 17 {
            f.unsupported(
                18,
                "MAXBIS",
                "NLPARM third continuation (MAXBIS, MAXR, RTOLB) is not supported",
            );
        }
        if f.has_errors() {
            return Err(f.errors);
        }
        Ok(locate(
            raw,
            Nlparm {
                id,
                ninc,
                kmethod,
                kstep,
                maxiter,
                conv,
                intout,
                epsu,
                epsp,
                epsw,
                maxdiv,
                maxqn,
                maxls,
                fstress,
                lstol,
            },
            17,
        ))
    }
}

impl WriteCard for Nlparm {
    fn card_name(&self) -> &'static str {
        "NLPARM"
    }
    fn values(&self) -> Vec<Value> {
        vec![
            self.id.0.into(),
            self.ninc.into(),
            Value::Blank,
            self.kmethod.clone().into(),
            self.kstep.into(),
            self.maxiter.into(),
            self.conv.clone().into(),
            self.intout.clone().into(),
            self.epsu.into(),
            self.epsp.into(),
            self.epsw.into(),
            self.maxdiv.into(),
            self.maxqn.into(),
            self.maxls.into(),
            self.fstress.into(),
            self.lstol.into(),
        ]
    }
}
