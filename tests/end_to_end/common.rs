//! Helpers shared by the end-to-end tests.

use tread::procedure::{self, RunFailure, RunOptions, RunSummary};

/// Run a deck given as text in a fresh directory; the directory lives as long as the
/// returned guard.
pub fn run_text(
    name: &str,
    text: &str,
) -> (tempfile::TempDir, Result<RunSummary, Box<RunFailure>>) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.inp"));
    std::fs::write(&path, text).unwrap();
    // A corpus of the suite's decks for mutation fuzzing of `tread run` (docs/fuzzing.md).
    if let Some(keep) = std::env::var_os("TREAD_KEEP_DECKS") {
        let _ = std::fs::write(
            std::path::Path::new(&keep).join(format!("{name}.inp")),
            text,
        );
    }
    let (deck, model, diags) = tread::load(&path, &Default::default());
    assert!(!diags.has_errors(), "deck errors: {:?}", diags.sorted());
    let options = RunOptions {
        job: name.to_string(),
        directory: dir.path().to_path_buf(),
        progress: false,
        command_line: vec!["test".into()],
        convention: Default::default(),
    };
    let result = procedure::run(&deck, &model, &options);
    (dir, result)
}

/// Run the deck `deck` of decks/paper/tire in a fresh directory with its mesh include
/// `mesh.0` replaced by `mesh.1` (copied along) and the `*PARAMETER` overrides `overrides`;
/// the run must succeed. The directory lives as long as the returned guard.
#[allow(dead_code, reason = "only the paper-tire test modules run these decks")]
pub fn run_paper_tire_deck(
    deck: &str,
    mesh: (&str, &str),
    overrides: Vec<(String, String)>,
) -> (tempfile::TempDir, tread::output::Odb) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/paper/tire");
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root.join(deck)).unwrap().replace(
        &format!("*INCLUDE, INPUT={}", mesh.0),
        &format!("*INCLUDE, INPUT={}", mesh.1),
    );
    assert!(text.contains(mesh.1), "{deck} does not include {}", mesh.0);
    let job = deck.trim_end_matches(".inp");
    std::fs::write(dir.path().join(deck), text).unwrap();
    std::fs::copy(root.join(mesh.1), dir.path().join(mesh.1)).unwrap();
    let options = tread::ReadOptions { overrides };
    let (deck, model, diags) = tread::load(&dir.path().join(deck), &options);
    assert!(!diags.has_errors(), "{:?}", diags.sorted());
    let run = RunOptions {
        job: job.into(),
        directory: dir.path().to_path_buf(),
        progress: false,
        command_line: vec!["test".into()],
        convention: Default::default(),
    };
    let summary = ok(procedure::run(&deck, &model, &run));
    let odb = tread::output::Odb::open(&summary.odb).unwrap();
    (dir, odb)
}

/// The "largest residual" of every Newton iteration logged in `text` (a `JOB.msg` or one
/// increment's block of it), in order.
#[allow(dead_code, reason = "not every test crate checks convergence")]
pub fn residuals(text: &str) -> Vec<f64> {
    text.lines()
        .filter_map(|l| l.split("largest residual").nth(1))
        .filter_map(|r| r.split_whitespace().next()?.parse().ok())
        .collect()
}

/// One C3D8H unit cube (element set CUBE) with its faces as node sets BOTTOM, TOP, XMIN,
/// XMAX, YMIN, YMAX and node 7 (the corner at (1, 1, 1)) as CORNER: the mesh of the
/// one-element decks the material tests drive.
pub const UNIT_CUBE_C3D8H: &str = "*NODE, NSET=ALL
1, 0., 0., 0.
2, 1., 0., 0.
3, 1., 1., 0.
4, 0., 1., 0.
5, 0., 0., 1.
6, 1., 0., 1.
7, 1., 1., 1.
8, 0., 1., 1.
*ELEMENT, TYPE=C3D8H, ELSET=CUBE
1, 1, 2, 3, 4, 5, 6, 7, 8
*NSET, NSET=BOTTOM
1, 2, 3, 4
*NSET, NSET=TOP
5, 6, 7, 8
*NSET, NSET=XMIN
1, 4, 5, 8
*NSET, NSET=XMAX
2, 3, 6, 7
*NSET, NSET=YMIN
1, 2, 5, 6
*NSET, NSET=YMAX
3, 4, 7, 8
*NSET, NSET=CORNER
7
";

/// The summary of a run that must succeed; otherwise the test fails with every diagnostic
/// (code, message, help).
pub fn ok(result: Result<RunSummary, Box<RunFailure>>) -> RunSummary {
    match result {
        Ok(s) => s,
        Err(f) => panic!(
            "run failed: {:?}",
            f.diagnostics
                .iter()
                .map(|d| format!("{}: {} {:?}", d.code, d.message, d.help))
                .collect::<Vec<_>>()
        ),
    }
}

/// The diagnostics (`code: message`) of a run that must be refused.
pub fn failed(result: Result<RunSummary, Box<RunFailure>>) -> Vec<String> {
    match result {
        Ok(_) => panic!("the run should have been refused"),
        Err(f) => f
            .diagnostics
            .iter()
            .map(|d| format!("{}: {}", d.code, d.message))
            .collect(),
    }
}

/// Per FE increment (from JOB.msg): the step time and the largest residual force of the
/// iteration that passed the convergence test, relative to the force scale q̃.
pub fn final_residuals(msg: &std::path::Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(msg).unwrap();
    let mut out = Vec::new();
    let (mut time, mut q, mut residual) = (0.0, 1.0, 0.0);
    for line in text.lines() {
        if let Some(rest) = line.split("step time ").nth(1) {
            time = rest.split(',').next().unwrap().trim().parse().unwrap();
            q = line.rsplit("q = ").next().unwrap().trim().parse().unwrap();
        } else if line.contains("largest residual") {
            residual = line.split_whitespace().nth(4).unwrap().parse().unwrap();
        } else if line.contains("converged in") {
            out.push((time, residual / q));
        }
    }
    out
}

/// xorshift64* with Box-Muller: seeded Gaussian noise for made-up recordings.
pub struct Noise(pub u64);

impl Noise {
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    pub fn gaussian(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// A loop recording `out` (time, U3@TIP, RF3@TOP) of the one-element homogeneous test
/// `deck` at `overrides`, driven at the material point, with Gaussian noise of `noise` ×
/// the force's peak magnitude (seeded by `seed`). Returns the noise's standard deviation
/// over the recorded force's range (the NRMSE scale).
pub fn noisy_loop_recording(
    deck: &std::path::Path,
    overrides: &[(&str, &str)],
    noise: f64,
    seed: u64,
    out: &std::path::Path,
) -> f64 {
    let options = tread::ReadOptions {
        overrides: overrides
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
    };
    let (_, model, diags) = tread::load(deck, &options);
    assert!(!diags.has_errors());
    let test = tread::calibrate::homogeneous::HomogeneousTest::recognise(&model, None).unwrap();
    let material = tread::material::registry::build(&model.materials.list[test.material]).unwrap();
    let history = tread::point::drive(material.as_ref(), &test.program).unwrap();
    let rf = test.series(&history, "RF3@TOP").unwrap();
    let u = test.series(&history, "U3@TIP").unwrap();
    let peak = rf.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut rng = Noise(seed);
    let mut text = String::from("time [s],U3@TIP [mm],RF3@TOP [N]\n");
    let mut values = Vec::new();
    for i in 0..history.time.len() {
        let f = rf[i] + noise * peak * rng.gaussian();
        values.push(f);
        text.push_str(&format!("{:e},{:e},{:e}\n", history.time[i], u[i], f));
    }
    std::fs::write(out, text).unwrap();
    let range = values.iter().fold(f64::NEG_INFINITY, |a, v| a.max(*v))
        - values.iter().fold(f64::INFINITY, |a, v| a.min(*v));
    noise * peak / range
}

/// The `*ELEMENT` data lines of a structured block of `nx × ny × nz` C3D8-ordered bricks
/// (elements numbered from 1, i fastest) on the grid of node labels 1 + i + (nx+1)(j +
/// (ny+1)k): the connectivity every block-building test writes.
pub fn brick_elements(nx: usize, ny: usize, nz: usize) -> String {
    hex_elements([nx, ny, nz], 1, |i, j, k| {
        1 + i + (nx + 1) * (j + (ny + 1) * k)
    })
}

/// The `*ELEMENT` data lines of `nx × ny × nz` C3D8-ordered bricks on a structured grid
/// whose node (i, j, k) has label `id(i, j, k)` (offset grids, rings that close on
/// themselves), elements numbered from `first`, i fastest.
pub fn hex_elements(
    [nx, ny, nz]: [usize; 3],
    first: usize,
    id: impl Fn(usize, usize, usize) -> usize,
) -> String {
    let mut s = String::new();
    let mut e = first;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                s += &format!(
                    "{e}, {}, {}, {}, {}, {}, {}, {}, {}\n",
                    id(i, j, k),
                    id(i + 1, j, k),
                    id(i + 1, j + 1, k),
                    id(i, j + 1, k),
                    id(i, j, k + 1),
                    id(i + 1, j, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i, j + 1, k + 1)
                );
                e += 1;
            }
        }
    }
    s
}
