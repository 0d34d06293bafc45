//! Fuzzing of the case loader (issue 16): proptest-generated RON texts (every case file of
//! `cases/` mutated: numbers replaced by extreme values, characters inserted, cut or
//! swapped), formulas, and `--set` overrides. No input may panic, hang or abort: each must
//! load or end in a `CaseError`, within a bounded time. CI runs the default number of cases;
//! `PROPTEST_CASES=10000 cargo test -p marea-case --test fuzz` runs longer.

use marea_case::Case;
use marea_case::formula::Formula;
use proptest::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

/// Longest a single input may take before it counts as a hang (s). The largest lattice a
/// case may ask for is refused for memory or nodes before it is filled; a case that passes
/// builds at its own resolution in under a second.
const HANG_S: u64 = 60;

fn case_texts() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../cases");
    let mut v: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Runs `f` on a thread and fails when it panics or outlives [`HANG_S`].
fn bounded<F: FnOnce() + Send + 'static>(what: String, f: F) -> Result<(), TestCaseError> {
    let (tx, rx) = mpsc::channel();
    let h = std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
            let _ = tx.send(r.is_ok());
        })
        .unwrap();
    match rx.recv_timeout(Duration::from_secs(HANG_S)) {
        Ok(true) => {
            h.join().ok();
            Ok(())
        }
        Ok(false) => Err(TestCaseError::fail(format!("panicked on: {what}"))),
        Err(_) => Err(TestCaseError::fail(format!(
            "no answer within {HANG_S} s on: {what}"
        ))),
    }
}

/// Values that break naive code: zero, signs, the limits of f64, huge and tiny magnitudes.
const NUMBERS: &[&str] = &[
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "1e300",
    "-1",
    "0.5",
    "3",
    "4294967296",
    "18446744073709551616",
    "1e10",
    "7000",
    "NaN",
    "inf",
    "-inf",
    "1e-300",
];

/// Edits of a text: replace the k-th number by one of [`NUMBERS`], insert or delete
/// characters at a byte position, or duplicate a slice.
#[derive(Clone, Debug)]
enum Edit {
    Number(usize, usize),
    Insert(usize, String),
    Delete(usize, usize),
    Duplicate(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), 0..NUMBERS.len()).prop_map(|(k, v)| Edit::Number(k, v)),
        2 => (any::<usize>(), "[(){}\\[\\],:\"a-zA-Z0-9_.+*/^ -]{1,6}")
            .prop_map(|(k, s)| Edit::Insert(k, s)),
        2 => (any::<usize>(), 1usize..40).prop_map(|(k, n)| Edit::Delete(k, n)),
        1 => (any::<usize>(), 1usize..60).prop_map(|(k, n)| Edit::Duplicate(k, n)),
    ]
}

fn floor_char(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte spans of the numbers of `text` (digits with sign, point, exponent) outside `//`
/// comments.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i].is_ascii_digit() {
            let s = i;
            while i < b.len()
                && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E' | b'-'))
            {
                i += 1;
            }
            spans.push((s, i));
        } else {
            i += 1;
        }
    }
    spans
}

fn apply(text: &str, e: &Edit) -> String {
    let n = text.len().max(1);
    match e {
        Edit::Number(k, v) => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (s, t) = spans[k % spans.len()];
            format!("{}{}{}", &text[..s], NUMBERS[*v], &text[t..])
        }
        Edit::Insert(k, s) => {
            let i = floor_char(text, k % n);
            format!("{}{}{}", &text[..i], s, &text[i..])
        }
        Edit::Delete(k, len) => {
            let i = floor_char(text, k % n);
            let j = floor_char(text, i + len);
            format!("{}{}", &text[..i], &text[j..])
        }
        Edit::Duplicate(k, len) => {
            let i = floor_char(text, k % n);
            let j = floor_char(text, i + len);
            format!("{}{}{}", &text[..j], &text[i..j], &text[j..])
        }
    }
}

/// Loading a case runs every check and fills the lattice; a case that loads is also built
/// (the scene: fluid, walls, bodies), as `marea run` would before its first step.
fn load_and_build(text: &str, origin: &str) {
    if let Ok(case) = Case::from_ron_str(text, origin) {
        let _ = case.build();
    }
}

/// Formula texts: tokens of the grammar (numbers, names, operators, functions, brackets),
/// in any order, and arbitrary strings.
fn formula_text() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        Just("x".to_string()),
        Just("y".to_string()),
        Just("pi".to_string()),
        Just("rho0".to_string()),
        Just("A".to_string()),
        Just("unknown".to_string()),
        prop::sample::select(NUMBERS).prop_map(str::to_string),
        prop::sample::select(vec![
            "+", "-", "*", "/", "^", "(", ")", ",", "sin", "cos", "exp", "sqrt", "log", "abs",
            "tanh", "atan2", "e", "E", ".", "1e", "2.5e-3",
        ])
        .prop_map(str::to_string),
    ];
    prop_oneof![
        4 => prop::collection::vec(token, 0..24).prop_map(|v| v.join("")),
        1 => ".{0,40}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Mutated case files load or are refused; none panics or hangs.
    #[test]
    fn mutated_case_files_never_panic(which in any::<usize>(), edits in prop::collection::vec(edit(), 1..4)) {
        let texts = case_texts();
        let (name, text) = &texts[which % texts.len()];
        let mut t = text.clone();
        for e in &edits {
            t = apply(&t, e);
        }
        let what = format!("{name} with {edits:?}");
        bounded(what, move || load_and_build(&t, "fuzz.ron"))?;
    }

    /// Formulas parse and evaluate or are refused with an error; none panics.
    #[test]
    fn formulas_never_panic(text in formula_text(), x in -1e3f64..1e3, y in -1e3f64..1e3) {
        let what = format!("formula {text:?}");
        bounded(what, move || {
            let mut known = BTreeMap::new();
            known.insert("A".to_string(), 2.0);
            known.insert("rho0".to_string(), 1000.0);
            known.insert("pi".to_string(), std::f64::consts::PI);
            if let Ok(f) = Formula::parse("fuzz.ron", "initial.pressure", &text, &known, true) {
                let _ = f.eval_checked("fuzz.ron", x, y);
            }
        })?;
    }

    /// `--set` overrides with any key of the list (and unknown ones) and any value text.
    #[test]
    fn set_overrides_never_panic(
        key in prop_oneof![
            prop::sample::select(marea_case::SET_KEYS.to_vec()).prop_map(str::to_string),
            "[a-z_.]{1,20}",
        ],
        value in prop_oneof![
            prop::sample::select(NUMBERS).prop_map(str::to_string),
            Just("None".to_string()),
            Just("Some(0.01)".to_string()),
            Just("Some(Bogus)".to_string()),
            ".{0,16}",
        ],
        which in any::<usize>(),
    ) {
        let texts = case_texts();
        let (name, text) = texts[which % texts.len()].clone();
        let what = format!("{name} --set {key}={value}");
        bounded(what, move || {
            if let Ok(mut c) = Case::from_ron_str(&text, "fuzz.ron")
                && c.set(&key, &value).is_ok()
            {
                let _ = c.build();
            }
        })?;
    }
}

/// Deep nesting must not overflow the stack (an abort, not a panic): the RON parser's
/// recursion limit and the formula parser both answer with an error.
#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let deep_ron = format!("Case{}", "(".repeat(100_000));
    bounded("deep RON".into(), move || {
        assert!(Case::from_ron_str(&deep_ron, "deep.ron").is_err());
    })
    .unwrap();
    let deep_formula = format!("{}x{}", "(".repeat(100_000), ")".repeat(100_000));
    bounded("deep formula".into(), move || {
        let _ = Formula::parse(
            "deep.ron",
            "initial.pressure",
            &deep_formula,
            &BTreeMap::new(),
            true,
        );
    })
    .unwrap();
}

/// Every number of every case file replaced, one at a time, by the largest and by the
/// smallest magnitudes: loaded and built or refused, never a panic. (Random search found a
/// solid of 1e308 m overflowing the ghost lattice's integer index in `poiseuille.ron`.)
#[test]
fn every_number_of_every_case_at_the_extremes() {
    for (name, text) in case_texts() {
        let spans = number_spans(&text).len();
        for k in 0..spans {
            for v in ["1e308", "-1e308", "5e-324"] {
                let i = NUMBERS.iter().position(|&x| x == v).unwrap();
                let t = apply(&text, &Edit::Number(k, i));
                bounded(format!("{name}: number {k} = {v}"), move || {
                    load_and_build(&t, "fuzz.ron")
                })
                .unwrap();
            }
        }
    }
}
