//! Output requests across steps (issue 2, `*OUTPUT, OP=`): requests apply to the step that
//! defines them and to every later step until respecified; `OP=ADD` (the default) adds to
//! the continued requests, `OP=NEW` discontinues them, `OP=REPLACE, NAME=` replaces the one
//! of that name (Abaqus Analysis User's Guide, "Output to the output database"). A linear
//! spring under a load is run through two static steps of four fixed increments each, and
//! the history series' sample times are read back from the ODB.

use crate::common::{ok, run_text};
use tread::output::Odb;

/// Two static steps on a grounded SPRING1 (k = 2) at node P; `step1`/`step2` are the
/// history requests of each step (keyword line options and the variable).
fn two_steps(step1: &str, step2: &str) -> String {
    format!(
        "*NODE, NSET=P\n1, 0., 0., 0.\n*ELEMENT, TYPE=SPRING1, ELSET=S\n1, 1\n\
         *SPRING, ELSET=S\n1\n2.\n*BOUNDARY\nP, 2, 3\n\
         *STEP\n*STATIC, DIRECT\n0.25, 1.\n*CLOAD\nP, 1, 1.\n{step1}*END STEP\n\
         *STEP\n*STATIC, DIRECT\n0.25, 1.\n*CLOAD\nP, 1, 2.\n{step2}*END STEP\n"
    )
}

/// `*OUTPUT, HISTORY` with `options` on the keyword line, writing `variable` at P.
fn history(options: &str, variable: &str) -> String {
    format!("*OUTPUT, HISTORY{options}\n*NODE OUTPUT, NSET=P\n{variable}\n")
}

/// The total times at which each series was written, by name.
fn sample_times(name: &str, deck: &str) -> Vec<(String, Vec<f64>)> {
    let (dir, result) = run_text(name, deck);
    ok(result);
    let odb = Odb::open(&dir.path().join(format!("{name}.h5"))).unwrap();
    let mut names = odb.history_names().unwrap();
    names.sort();
    names
        .into_iter()
        .map(|n| {
            let t = odb.history(&n).unwrap().total_time;
            (n, t)
        })
        .collect()
}

fn times_of<'a>(series: &'a [(String, Vec<f64>)], name: &str) -> &'a [f64] {
    &series
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no series {name} in {series:?}"))
        .1
}

/// Requirement (OP=ADD, the default): the first step's U1 request goes on in the second
/// step, next to the second step's CF1; a request repeated in a later step gives one series.
#[test]
fn requests_continue_into_later_steps_and_add_up() {
    let deck = two_steps(
        &history("", "U1"),
        &(history("", "CF1") + &history(", OP=ADD", "U1")),
    );
    let series = sample_times("op_add", &deck);
    assert_eq!(series.len(), 2, "{series:?}");
    let u = times_of(&series, "U1@P");
    let cf = times_of(&series, "CF1@P");
    // Increment 0 and four increments per step.
    assert_eq!(u.len(), 10, "U1 in both steps: {u:?}");
    assert!((u[u.len() - 1] - 2.0).abs() < 1e-12);
    assert_eq!(cf.len(), 5, "CF1 in the second step only: {cf:?}");
    assert!(cf.iter().all(|&t| t >= 1.0 - 1e-12));
}

/// Requirement (OP=NEW): the second step's request discontinues the first step's.
#[test]
fn op_new_discontinues_the_earlier_requests() {
    let deck = two_steps(&history("", "U1"), &history(", OP=NEW", "CF1"));
    let series = sample_times("op_new", &deck);
    let u = times_of(&series, "U1@P");
    assert_eq!(u.len(), 5, "U1 in the first step only: {u:?}");
    assert!(u.iter().all(|&t| t <= 1.0 + 1e-12));
    assert_eq!(times_of(&series, "CF1@P").len(), 5);
}

/// Requirement (OP=REPLACE, NAME=): only the request of that name is replaced; another
/// continued request goes on.
#[test]
fn op_replace_replaces_the_request_of_that_name() {
    let deck = two_steps(
        &(history(", NAME=DISPLACEMENT", "U1") + &history(", NAME=FORCE", "CF1")),
        &history(", NAME=DISPLACEMENT, OP=REPLACE", "RF1"),
    );
    let series = sample_times("op_replace", &deck);
    assert_eq!(
        times_of(&series, "U1@P").len(),
        5,
        "U1 replaced after step 1"
    );
    assert_eq!(times_of(&series, "CF1@P").len(), 10, "FORCE continued");
    assert_eq!(times_of(&series, "RF1@P").len(), 5, "RF1 from step 2");
}

/// Requirement (each request keeps its frequency): a continued request written every
/// increment and a new one every second increment write at the union of their times;
/// alone, FREQUENCY=2 writes increments 0, 2, 4 (and the last).
#[test]
fn continued_requests_keep_their_frequencies() {
    let alone = two_steps(&history("", "U1"), &history(", OP=NEW, FREQUENCY=2", "CF1"));
    let series = sample_times("frequency_alone", &alone);
    assert_eq!(times_of(&series, "CF1@P"), &[1.0, 1.5, 2.0]);
    let both = two_steps(&history("", "U1"), &history(", FREQUENCY=2", "CF1"));
    let series = sample_times("frequency_union", &both);
    assert_eq!(times_of(&series, "CF1@P").len(), 5);
}
