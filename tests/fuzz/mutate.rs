//! A seeded mutation driver for the stable toolchain (cargo-fuzz needs nightly): seed inputs
//! from the repository, mutated by byte flips, field swaps, numeric-field replacement with
//! extremes, line deletion and duplication, continuation breaking, truncation and splicing.
//! Deterministic for a seed (`GEARFE_FUZZ_SEED`), so a reported case can be replayed.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The driver's generator: the library's seeded SplitMix64 (one home for it).
#[derive(Clone)]
pub struct Rng(gearfe::gear::effects::SplitMix64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(gearfe::gear::effects::SplitMix64(seed))
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
    pub fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

/// Numeric texts at and beyond the edges of what the readers and the arithmetic handle.
pub const EXTREMES: &[&str] = &[
    "1.+300",
    "-1.+300",
    "1.-300",
    "5.-324",
    "1.+154",
    "-1.+154",
    "0.",
    "-0.",
    "0",
    "-1",
    "1e999",
    "-1e999",
    "1e308",
    "4.9e-324",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1.+",
    "1.-",
    ".",
    "-.",
    "+",
    "1e",
    "99999999",
    "100000000",
    "2147483648",
    "4294967296",
    "9223372036854775808",
    "-9223372036854775809",
    "18446744073709551616",
    "1.7976931348623157e308",
    "",
    " ",
    "1,2",
    "0.0000001",
    "1.E+38",
    "-2",
    "65",
    "7",
    "123456",
    "1234567",
    "0x10",
    "1_000",
];

/// Bytes worth inserting: field and line syntax of the formats.
const SPECIAL: &[u8] = b",+*$\t \n.-eE0123456789=#[]\"'\r";

/// Mutate `input` with 1-4 operators; `other` is a second seed for splicing.
pub fn mutate(rng: &mut Rng, input: &str, other: &str) -> String {
    let mut s = input.to_string();
    let n = 1 + rng.below(4);
    for _ in 0..n {
        s = match rng.below(10) {
            0 => byte_flip(rng, &s),
            1 => field_swap(rng, &s),
            2 | 3 => numeric_replace(rng, &s),
            4 => line_delete(rng, &s),
            5 => line_duplicate(rng, &s),
            6 => continuation_break(rng, &s),
            7 => truncate(rng, &s),
            8 => splice(rng, &s, other),
            _ => insert_special(rng, &s),
        };
    }
    s
}

fn lines(s: &str) -> Vec<&str> {
    s.split_inclusive('\n').collect()
}

fn byte_flip(rng: &mut Rng, s: &str) -> String {
    let mut b = s.as_bytes().to_vec();
    if b.is_empty() {
        return s.to_string();
    }
    let i = rng.below(b.len());
    b[i] ^= 1 << rng.below(8);
    // Invalid UTF-8 is a real input too (the deck reader replaces it); keep the text valid
    // here since the string readers take &str.
    String::from_utf8_lossy(&b).into_owned()
}

fn insert_special(rng: &mut Rng, s: &str) -> String {
    let mut b = s.as_bytes().to_vec();
    let i = rng.below(b.len() + 1);
    b.insert(i, *rng.pick(SPECIAL));
    String::from_utf8_lossy(&b).into_owned()
}

/// Byte ranges of the fields of one line: comma-separated, or 8-column slots.
fn field_ranges(line: &str) -> Vec<(usize, usize)> {
    let body = line.trim_end_matches(['\n', '\r']);
    if body.contains(',') {
        let mut out = Vec::new();
        let mut start = 0;
        for (i, c) in body.char_indices() {
            if c == ',' {
                out.push((start, i));
                start = i + 1;
            }
        }
        out.push((start, body.len()));
        out
    } else {
        (0..body.len())
            .step_by(8)
            .filter(|&a| body.is_char_boundary(a))
            .map(|a| {
                let mut e = (a + 8).min(body.len());
                while !body.is_char_boundary(e) {
                    e -= 1;
                }
                (a, e)
            })
            .collect()
    }
}

fn with_line(rng: &mut Rng, s: &str, f: impl FnOnce(&mut Rng, &str) -> String) -> String {
    let ls = lines(s);
    if ls.is_empty() {
        return s.to_string();
    }
    let i = rng.below(ls.len());
    let new = f(rng, ls[i]);
    let mut out = String::with_capacity(s.len() + 16);
    for (k, l) in ls.iter().enumerate() {
        out.push_str(if k == i { &new } else { l });
    }
    out
}

fn field_swap(rng: &mut Rng, s: &str) -> String {
    with_line(rng, s, |rng, l| {
        let r = field_ranges(l);
        if r.len() < 2 {
            return l.to_string();
        }
        let (a, b) = (rng.below(r.len()), rng.below(r.len()));
        let (a, b) = (a.min(b), a.max(b));
        if a == b {
            return l.to_string();
        }
        let (ra, rb) = (r[a], r[b]);
        format!(
            "{}{}{}{}{}",
            &l[..ra.0],
            &l[rb.0..rb.1],
            &l[ra.1..rb.0],
            &l[ra.0..ra.1],
            &l[rb.1..]
        )
    })
}

/// Replace one field of a line (numeric or not) with an extreme, padded to the slot width
/// for fixed-format lines so the columns stay aligned.
fn numeric_replace(rng: &mut Rng, s: &str) -> String {
    with_line(rng, s, |rng, l| {
        // TOML/CSV: replace a number-looking token anywhere in the line.
        let tokens: Vec<(usize, usize)> = number_tokens(l);
        let use_tokens = !tokens.is_empty() && (l.contains('=') || rng.below(2) == 0);
        let (a, e) = if use_tokens {
            *rng.pick(&tokens)
        } else {
            let r = field_ranges(l);
            if r.is_empty() {
                return l.to_string();
            }
            *rng.pick(&r)
        };
        let v = *rng.pick(EXTREMES);
        let fixed = !l.contains(',') && !use_tokens;
        let rep = if fixed {
            format!("{v:<8}")
        } else {
            v.to_string()
        };
        format!("{}{}{}", &l[..a], rep, &l[e..])
    })
}

/// Byte ranges of runs that look like numbers (digits, sign, point, exponent).
fn number_tokens(l: &str) -> Vec<(usize, usize)> {
    let b = l.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() || (b[i] == b'.' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
            let mut a = i;
            if a > 0 && (b[a - 1] == b'-' || b[a - 1] == b'+') {
                a -= 1;
            }
            let mut e = i;
            while e < b.len() && (b[e].is_ascii_alphanumeric() || b"+-.".contains(&b[e])) {
                e += 1;
            }
            out.push((a, e));
            i = e;
        } else {
            i += 1;
        }
    }
    out
}

fn line_delete(rng: &mut Rng, s: &str) -> String {
    let ls = lines(s);
    if ls.is_empty() {
        return String::new();
    }
    let i = rng.below(ls.len());
    ls.iter()
        .enumerate()
        .filter(|(k, _)| *k != i)
        .map(|(_, l)| *l)
        .collect()
}

fn line_duplicate(rng: &mut Rng, s: &str) -> String {
    let ls = lines(s);
    if ls.is_empty() {
        return String::new();
    }
    let i = rng.below(ls.len());
    let times = 1 + rng.below(3);
    let mut out = String::with_capacity(s.len() + ls[i].len() * times);
    for (k, l) in ls.iter().enumerate() {
        out.push_str(l);
        if k == i {
            for _ in 0..times {
                out.push_str(l);
                if !l.ends_with('\n') {
                    out.push('\n');
                }
            }
        }
    }
    out
}

/// Break a continuation: drop or alter the marker of a continuation line, blank field 10 of
/// the line before, or put a blank or comment line between.
fn continuation_break(rng: &mut Rng, s: &str) -> String {
    let ls = lines(s);
    let conts: Vec<usize> = ls
        .iter()
        .enumerate()
        .filter(|(_, l)| l.starts_with(['+', '*', ',']) || l.starts_with("        "))
        .map(|(k, _)| k)
        .collect();
    if conts.is_empty() {
        return s.to_string();
    }
    let i = *rng.pick(&conts);
    let how = rng.below(5);
    let mut out = String::with_capacity(s.len() + 16);
    for (k, l) in ls.iter().enumerate() {
        if k + 1 == i && how == 0 {
            // Cut the previous line at column 72 (its field 10 marker).
            let cut = l.char_indices().nth(72).map_or(l.len(), |(b, _)| b);
            out.push_str(&l[..cut]);
            out.push('\n');
            continue;
        }
        if k == i {
            match how {
                1 => out.push_str(l.get(1..).unwrap_or("")),
                2 => {
                    out.push_str("+XQZ");
                    out.push_str(l.get(4..).unwrap_or(""));
                }
                3 => {
                    out.push('\n');
                    out.push_str(l);
                }
                4 => {
                    out.push_str("$ broken\n");
                    out.push_str(l);
                }
                _ => out.push_str(l),
            }
            continue;
        }
        out.push_str(l);
    }
    out
}

fn truncate(rng: &mut Rng, s: &str) -> String {
    if s.is_empty() {
        return String::new();
    }
    let mut i = rng.below(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    s[..i].to_string()
}

fn splice(rng: &mut Rng, s: &str, other: &str) -> String {
    let ol = lines(other);
    if ol.is_empty() {
        return s.to_string();
    }
    let start = rng.below(ol.len());
    let n = 1 + rng.below(4);
    let chunk: String = ol[start..(start + n).min(ol.len())].concat();
    let ls = lines(s);
    let at = rng.below(ls.len() + 1);
    let mut out = String::with_capacity(s.len() + chunk.len());
    for (k, l) in ls.iter().enumerate() {
        if k == at {
            out.push_str(&chunk);
        }
        out.push_str(l);
    }
    if at == ls.len() {
        out.push_str(&chunk);
    }
    out
}

/// One seed input: where it came from and its text.
pub struct Seed {
    pub path: PathBuf,
    pub text: String,
}

/// Seeds: the files under `dir` (recursively) whose names end in one of `exts`, each cut to
/// at most `max_lines` lines (the long encoder records would otherwise make every case slow).
pub fn seeds(dirs: &[&str], exts: &[&str], max_bytes: usize, max_lines: usize) -> Vec<Seed> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for d in dirs {
        let mut stack = vec![root.join(d)];
        while let Some(p) = stack.pop() {
            let Ok(rd) = std::fs::read_dir(&p) else {
                continue;
            };
            let mut entries: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
            entries.sort();
            for e in entries {
                if e.is_dir() {
                    stack.push(e);
                    continue;
                }
                let name = e.to_string_lossy().to_string();
                if !exts.iter().any(|x| name.ends_with(x)) {
                    continue;
                }
                let Ok(meta) = std::fs::metadata(&e) else {
                    continue;
                };
                if meta.len() as usize > max_bytes {
                    continue;
                }
                if let Ok(t) = std::fs::read_to_string(&e) {
                    let text: String = t.split_inclusive('\n').take(max_lines).collect();
                    out.push(Seed { path: e, text });
                }
            }
        }
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    out
}

/// Outcome of a fuzz run of one target.
#[derive(Debug, Default)]
pub struct Report {
    pub cases: u64,
    pub panics: u64,
    /// (case number, seed path, panic message) of the first few panics.
    pub first: Vec<(u64, String, String)>,
    pub elapsed: Duration,
}

/// Budget: `GEARFE_FUZZ_CASES` cases when set, else `GEARFE_FUZZ_SECS` seconds (default
/// `default_secs`).
pub fn budget(default_secs: f64) -> (Option<u64>, Duration) {
    let cases = std::env::var("GEARFE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.trim().parse().ok());
    let secs = std::env::var("GEARFE_FUZZ_SECS")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .unwrap_or(default_secs);
    (cases, Duration::from_secs_f64(secs.max(0.0)))
}

pub fn seed_value() -> u64 {
    std::env::var("GEARFE_FUZZ_SEED")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(0x6765_6172_6665_2121) // "gearfe!!"
}

fn quiet_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            // Panics inside fuzz cases are counted and reported by the driver; others (a
            // failing assert of the test itself) print as usual.
            if !IN_CASE.with(|c| c.get()) {
                default(info);
            } else {
                let loc = info
                    .location()
                    .map(|l| format!("{}:{}", l.file(), l.line()))
                    .unwrap_or_default();
                LAST_LOC.with(|c| *c.borrow_mut() = loc);
            }
        }));
    });
}

thread_local! {
    static IN_CASE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    static LAST_LOC: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// Run `target` on mutated seeds within the budget, catching and counting panics. Cases that
/// panicked are written to `target/fuzz-failures/<name>-<case>.txt` for replay.
pub fn run(name: &str, seeds: &[Seed], default_secs: f64, target: impl Fn(&Path, &str)) -> Report {
    assert!(!seeds.is_empty(), "{name}: no seed inputs found");
    quiet_panics();
    let (cases, time) = budget(default_secs);
    let mut rng = Rng::new(
        seed_value()
            ^ name
                .bytes()
                .fold(0u64, |h, b| h.wrapping_mul(31) ^ b as u64),
    );
    let trace = std::env::var("GEARFE_FUZZ_TRACE").is_ok_and(|v| v == "1");
    let current = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("target/fuzz-failures/{name}-current.txt"));
    if trace {
        let _ = std::fs::create_dir_all(current.parent().unwrap_or(Path::new(".")));
    }
    let t0 = Instant::now();
    let mut rep = Report::default();
    loop {
        match cases {
            Some(n) if rep.cases >= n => break,
            None if t0.elapsed() >= time => break,
            _ => {}
        }
        let s = rng.pick(seeds);
        let o = rng.pick(seeds);
        // Every 16th case runs an unmutated seed, so the well-formed paths stay covered.
        let input = if rep.cases % 16 == 0 {
            s.text.clone()
        } else {
            mutate(&mut rng, &s.text, &o.text)
        };
        if trace {
            // A case that hangs or exhausts memory cannot be caught: keep it on disk first.
            let _ = std::fs::write(&current, &input);
        }
        IN_CASE.with(|c| c.set(true));
        let r = catch_unwind(AssertUnwindSafe(|| target(&s.path, &input)));
        IN_CASE.with(|c| c.set(false));
        if let Err(p) = r {
            rep.panics += 1;
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            let loc = LAST_LOC.with(|c| c.borrow().clone());
            if rep.first.len() < 5 {
                let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
                let _ = std::fs::create_dir_all(&dir);
                let _ = std::fs::write(dir.join(format!("{name}-{}.txt", rep.cases)), &input);
                rep.first.push((
                    rep.cases,
                    s.path.display().to_string(),
                    format!("{msg} at {loc}"),
                ));
            }
        }
        rep.cases += 1;
    }
    rep.elapsed = t0.elapsed();
    rep
}
