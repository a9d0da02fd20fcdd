//! The paper's curb drop-off (Song et al. 2008, "Curb Drop-Off Simulations", Figs. 12-16) on a
//! coarse, short variant of `decks/paper/tire/curb_dropoff_explicit.inp`: the 380/85R24 tire
//! of `make_tire.py` as 6 × 1 × 36 C3D8R elements (`tire_mesh_roll_test.inp`, carcass and
//! belt `*REBAR`, the rim closing an air `*FLUID CAVITY`), inflated to 160 kPa and loaded by
//! the wheel's 1950 kg under gravity in static steps, spun up to 2.4 m/s and rolled at that
//! line speed off the 5 in (0.127 m) step of a rigid analytical road, the hub a mixed rigid
//! body (height and, after the spin-up, spin free), bouncing with Table 1's `*HYSTERESIS`. Mass scaling to 1.5e-4 s keeps the run short (the
//! status file reports the added mass, about 13 %). The full-size runs and their figures are
//! in decks/paper/tire/README.md.

use tread::output::Odb;
use tread::post::bounce::{self, BounceOptions, PeakMode};

const STEP_HEIGHT: f64 = 0.127;
const LOAD_MASS: f64 = 1950.0;
/// `make_tire.py`'s rubber volume of the test mesh (its header) times 1100 kg/m³.
const TIRE_MASS: f64 = 57.6;
const GRAVITY: f64 = 9.81;
/// Start of the ROLL step (three static steps of 1 s, then the 0.05 s spin-up).
const RELEASE: f64 = 3.05;

fn run_short(speed: f64) -> (tempfile::TempDir, Odb) {
    run_deck(
        "curb_dropoff_explicit.inp",
        speed,
        ("tire_mesh_roll.inp", "tire_mesh_roll_test.inp"),
        &[("dt_target", "1.5e-4"), ("history_interval", "2e-3")],
    )
}

/// The implicit deck (`curb_dropoff_implicit.inp`, HHT, C3D8H) on the same 6 × 1 × 36 mesh
/// as hybrid elements (`tire_mesh_roll_test_hybrid.inp`), with increments of at most
/// `IMPLICIT_DT` (history at every increment).
fn run_short_implicit(speed: f64) -> (tempfile::TempDir, Odb) {
    run_deck(
        "curb_dropoff_implicit.inp",
        speed,
        (
            "tire_mesh_roll_hybrid.inp",
            "tire_mesh_roll_test_hybrid.inp",
        ),
        &[("dt", &IMPLICIT_DT.to_string())],
    )
}

/// Largest (and initial) increment of the implicit test run.
const IMPLICIT_DT: f64 = 1e-3;

/// The roll after the tire leaves the edge: two troughs of the hub height must fit (the
/// mean-reaction check spans them). The first trough comes 0.42 s after the release at
/// 2.4 m/s and 0.69 s at 1.1 m/s (the tire takes longer to roll off the edge), one bounce
/// period (0.5-0.65 s) before the second.
fn decay_after_the_edge(speed: f64) -> f64 {
    if speed >= 2.0 {
        0.75
    } else {
        0.9
    }
}

/// Run `deck` of decks/paper/tire with its mesh include `mesh.0` replaced by `mesh.1` and the
/// short variant's parameters (line speed `speed`, a 0.05 s spin-up, 0.02 s of approach,
/// [`decay_after_the_edge`]) plus `extra`.
fn run_deck(
    deck: &str,
    speed: f64,
    mesh: (&str, &str),
    extra: &[(&str, &str)],
) -> (tempfile::TempDir, Odb) {
    let set = |k: &str, v: &str| (k.to_string(), v.to_string());
    let mut overrides = vec![
        set("speed", &speed.to_string()),
        set("spinup", "0.05"),
        set("approach", "0.02"),
        set("decay", &decay_after_the_edge(speed).to_string()),
        set("tire_mass", &TIRE_MASS.to_string()),
    ];
    overrides.extend(extra.iter().map(|(k, v)| set(k, v)));
    crate::common::run_paper_tire_deck(deck, mesh, overrides)
}

/// Index range of the samples with RELEASE <= t.
fn from_release(t: &[f64]) -> std::ops::Range<usize> {
    t.partition_point(|&x| x < RELEASE - 1e-9)..t.len()
}

/// Local extrema of `y` on `range` (index, is_minimum), with a dead band `band` so that
/// ripple smaller than it is not a reversal.
fn extrema(y: &[f64], range: std::ops::Range<usize>, band: f64) -> Vec<(usize, bool)> {
    let mut out = Vec::new();
    let mut best = range.start;
    let mut falling: Option<bool> = None;
    for k in range.clone() {
        match falling {
            None => {
                if (y[k] - y[best]).abs() > band {
                    falling = Some(y[k] < y[best]);
                    best = k;
                }
            }
            Some(true) => {
                if y[k] < y[best] {
                    best = k;
                } else if y[k] > y[best] + band {
                    out.push((best, true));
                    falling = Some(false);
                    best = k;
                }
            }
            Some(false) => {
                if y[k] > y[best] {
                    best = k;
                } else if y[k] < y[best] - band {
                    out.push((best, false));
                    falling = Some(true);
                    best = k;
                }
            }
        }
    }
    out
}

/// Requirement (issue 7's tire pieces, issue 4's dynamics): a tire inflated through a fluid
/// cavity and loaded in static steps, rolled in explicit dynamics on a rigid road, falls off a
/// curb step and bounces with hysteretic damping. Checks:
/// - the hub keeps the prescribed line speed (0.9-1.2 times it: the check holds for the free-hub
///   variant too, whose drop pushes it forward);
/// - the hub falls the step height: the midpoint of the first trough and the following crest
///   of the hub height (the settled height of a bounce) is 0.127 m below the start within
///   0.02 m (the hub still bounces at the end of this short run);
/// - impulse balance: between the first two troughs of the hub height (where the hub's
///   vertical velocity is zero) the mean road reaction equals the weight within 5 %;
/// - energy: ETOTAL stays within 5 % of the impact energy m g h over the ROLL step (in
///   implicit runs ETOTAL + ALLND, the energy the integrator's numerical damping took);
/// - creep dissipation (ALLCD) grows more than twice as fast at the impact as while the
///   tire rolls off the edge, and the tire unloads below half the weight while falling;
/// - the hub acceleration's successive same-sign peaks (`tread post bounce`, half-waves
///   below 10 % of the largest dropped) decay, the second above 30 % of the first, one
///   bounce period (0.3-0.8 s) apart.
#[test]
fn coarse_tire_drops_off_the_curb_and_bounces() {
    let (_dir, odb) = run_short(2.4);
    let m = measure(&odb, "explicit", 2.4);
    m.check_physics();
}

/// What the drop-off checks measure on one run.
#[derive(Debug)]
#[allow(dead_code)]
struct DropMeasures {
    what: &'static str,
    /// The prescribed line speed.
    speed: f64,
    /// Hub height before the roll and its settled drop (midpoint of the first trough and crest).
    drop: f64,
    first_trough_time: f64,
    /// Mean road reaction between the first two troughs, and the weight.
    mean_reaction: f64,
    weight: f64,
    /// Largest |E − E(release)| over ROLL of E = ETOTAL + ALLND, and m g h.
    etotal_drift: f64,
    /// ALLND over ROLL (implicit; zero in explicit).
    numerical_roll: f64,
    impact_energy: f64,
    /// Smallest road reaction while falling, ALLCD rates falling and at the impact.
    lightest_reaction: f64,
    falling_rate: f64,
    impact_rate: f64,
    /// ALLCD over ROLL.
    allcd_roll: f64,
    /// Peak road reaction after the release.
    peak_reaction: f64,
    /// Hub speed range after the release.
    speed_range: (f64, f64),
    bounce: bounce::BounceReport,
}

/// The measurements of [`coarse_tire_drops_off_the_curb_and_bounces`] on a drop-off run.
fn measure(odb: &Odb, what: &'static str, speed: f64) -> DropMeasures {
    let z = odb.history("U3@HUBREF").unwrap();
    let vx = odb.history("V1@HUBREF").unwrap();
    let a = odb.history("A3@HUBREF").unwrap();
    let rf = odb.history("RF3@GROUNDREF").unwrap();
    let weight = (LOAD_MASS + TIRE_MASS) * GRAVITY;
    let impact_energy = (LOAD_MASS + TIRE_MASS) * GRAVITY * STEP_HEIGHT;

    let roll = from_release(&z.total_time);
    let z0 = z.value[roll.start];
    // The hub keeps about the line speed.
    let speed_range = from_release(&vx.total_time)
        .map(|k| vx.value[k])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });

    // Hub height extrema after the release (dead band 5 mm against the polygon ripple).
    let ext = extrema(&z.value, roll.clone(), 5e-3);
    let troughs: Vec<usize> = ext.iter().filter(|e| e.1).map(|e| e.0).collect();
    let crests: Vec<usize> = ext.iter().filter(|e| !e.1).map(|e| e.0).collect();
    assert!(!troughs.is_empty(), "no trough of the hub height: {ext:?}");
    let first_trough = troughs[0];
    let crest = *crests
        .iter()
        .find(|&&c| c > first_trough)
        .expect("a crest after the first trough");
    let settled = 0.5 * (z.value[first_trough] + z.value[crest]);
    let drop = z0 - settled;

    // Impulse balance between the first two troughs (v3 = 0 there).
    let second_trough = troughs
        .get(1)
        .copied()
        .expect("a second trough of the hub height");
    let (ta, tb) = (z.total_time[first_trough], z.total_time[second_trough]);
    let window: Vec<usize> = (0..rf.total_time.len())
        .filter(|&k| rf.total_time[k] >= ta && rf.total_time[k] <= tb)
        .collect();
    let impulse: f64 = window
        .windows(2)
        .map(|w| {
            0.5 * (rf.value[w[0]] + rf.value[w[1]]) * (rf.total_time[w[1]] - rf.total_time[w[0]])
        })
        .sum();
    let mean_reaction =
        impulse / (rf.total_time[*window.last().unwrap()] - rf.total_time[window[0]]);
    // Energy balance over the ROLL step.
    // Implicit runs: ETOTAL + ALLND, the energy HHT's numerical damping removed counted back
    // (`hht_numerical_dissipation_is_the_lost_energy`); explicit runs have no ALLND.
    let energies = odb.energies().unwrap();
    // ALLND is written from the first dynamic step on: the last samples of the energies'.
    let samples = energies.total_time.len();
    let mut numerical = vec![0.0; samples];
    if let Ok(h) = odb.history("ALLND@ASSEMBLY") {
        let offset = samples - h.value.len();
        assert_eq!(h.total_time[0], energies.total_time[offset]);
        numerical[offset..].copy_from_slice(&h.value);
    }
    let balance = |k: usize| energies.energies[k].etotal + numerical[k];
    let e_roll = from_release(&energies.total_time);
    let e0 = balance(e_roll.start);
    let worst = e_roll
        .clone()
        .map(|k| (balance(k) - e0).abs())
        .fold(0.0, f64::max);
    let numerical_roll = numerical.last().unwrap() - numerical[e_roll.start];
    // ALLCD rate while the tire rolls off the edge (the 0.1 s before the road reaction's
    // minimum, the tire nearly unloaded) against the impact on the lower level (the 0.1 s
    // before the first trough of the hub height).
    let allcd_at = |t: f64| {
        let k = energies
            .total_time
            .partition_point(|&x| x < t)
            .min(energies.total_time.len() - 1);
        energies.energies[k].allcd
    };
    let lightest = (roll.start..first_trough.min(rf.value.len()))
        .min_by(|&i, &j| rf.value[i].total_cmp(&rf.value[j]))
        .unwrap();
    let t_light = rf.total_time[lightest];
    let falling_rate = (allcd_at(t_light) - allcd_at(t_light - 0.1)) / 0.1;
    let impact_rate = (allcd_at(ta) - allcd_at(ta - 0.1)) / 0.1;
    // Decay of the hub acceleration after the first bounce.
    let ar = from_release(&a.total_time);
    let report = bounce::analyse(
        "A3@HUBREF",
        &a.total_time[ar.clone()],
        &a.value[ar.clone()],
        &BounceOptions {
            after: Some(RELEASE + 0.1),
            mean: Some(0.0),
            // Half-waves below 10 % of the first bounce are the ripple of tread elements
            // entering the footprint (about 23 Hz here), not bounces.
            min_peak: Some(0.1),
            peaks: PeakMode::SameSign,
            ..Default::default()
        },
    )
    .unwrap();
    let peak_reaction = from_release(&rf.total_time)
        .map(|k| rf.value[k])
        .fold(0.0, f64::max);
    let allcd_roll =
        energies.energies.last().unwrap().allcd - energies.energies[e_roll.start].allcd;
    DropMeasures {
        what,
        speed,
        drop,
        first_trough_time: ta,
        mean_reaction,
        weight,
        etotal_drift: worst,
        numerical_roll,
        impact_energy,
        lightest_reaction: rf.value[lightest],
        falling_rate,
        impact_rate,
        allcd_roll,
        peak_reaction,
        speed_range,
        bounce: report,
    }
}

impl DropMeasures {
    /// The checks of [`coarse_tire_drops_off_the_curb_and_bounces`].
    fn check_physics(&self) {
        let m = self;
        eprintln!(
            "{}: drop {:.4} m (first trough at {:.3} s); mean reaction {:.0} N vs weight {:.0} N; peak reaction {:.0} N; ETOTAL + ALLND drift {:.1} J vs m g h {:.0} J (ALLND {:.1} J); ALLCD {:.1} J over ROLL, {:.0} W falling, {:.0} W at the impact; A3 peaks {:.2} -> {:.2} m/s^2 (attenuation {:.3}, log decrement {:.3}, period {:?} s); hub speed {:.3}-{:.3} m/s",
            m.what, m.drop, m.first_trough_time, m.mean_reaction, m.weight, m.peak_reaction,
            m.etotal_drift, m.impact_energy, m.numerical_roll, m.allcd_roll, m.falling_rate, m.impact_rate,
            m.bounce.a1, m.bounce.a2, m.bounce.attenuation, m.bounce.log_decrement,
            m.bounce.damped_period, m.speed_range.0, m.speed_range.1
        );
        assert!(
            m.speed_range.0 > 0.9 * m.speed && m.speed_range.1 < 1.2 * m.speed,
            "{}: hub speed {:?} at a line speed of {} m/s",
            m.what,
            m.speed_range,
            m.speed
        );
        assert!(
            (m.drop - STEP_HEIGHT).abs() < 0.02,
            "{}: hub drop {} m",
            m.what,
            m.drop
        );
        assert!(
            (m.mean_reaction / m.weight - 1.0).abs() < 0.05,
            "{}: mean road reaction {} N between the first two troughs vs weight {} N",
            m.what,
            m.mean_reaction,
            m.weight
        );
        assert!(
            m.etotal_drift < 0.05 * m.impact_energy,
            "{}: ETOTAL + ALLND drifts by {} J over ROLL (impact energy {} J)",
            m.what,
            m.etotal_drift,
            m.impact_energy
        );
        assert!(
            m.lightest_reaction < 0.5 * m.weight,
            "{}: the tire never unloads while falling: {} N",
            m.what,
            m.lightest_reaction
        );
        assert!(
            m.impact_rate > 2.0 * m.falling_rate,
            "{}: ALLCD rate {} W at the impact vs {} W rolling off the edge",
            m.what,
            m.impact_rate,
            m.falling_rate
        );
        assert!(
            m.bounce.a2 < m.bounce.a1 && m.bounce.a2 > 0.3 * m.bounce.a1,
            "{}: acceleration peaks do not decay as bounces: {:?}",
            m.what,
            m.bounce.peaks
        );
        let period = m.bounce.damped_period.unwrap();
        assert!(
            period > 0.3 && period < 0.8,
            "{}: bounce period {period} s (peaks {:?})",
            m.what,
            m.bounce.peaks
        );
    }
}

/// Requirement (issue 7, the paper's own procedure, Figs. 12-16): the same short drop-off in
/// implicit dynamics (`curb_dropoff_implicit.inp`: HHT-MD, C3D8H with K = 1000 μ, increments
/// up to `IMPLICIT_DT`) at 2.4 m/s passes the physics checks
/// of [`coarse_tire_drops_off_the_curb_and_bounces`], and agrees with the explicit run where
/// the two models should agree (they differ in the rubber's bulk modulus, 20 μ in explicit,
/// the element (C3D8H against C3D8R) and the explicit run's 13 % added mass; the road's
/// contact stiffness is the same, `contact_penalty` of the decks): the settled hub drop within
/// 0.01 m, the mean road reaction over the first bounce within 3 % and the peak road reaction
/// within 20 % of each other.
///
/// Ignored: the implicit run takes minutes, not seconds (HHT on C3D8H with `*HYSTERESIS` at
/// up to `IMPLICIT_DT`: about 10 min, the whole test about 15 min at load 10 on the 2-core
/// machine; docs in decks/paper/tire/README.md). Run with
/// `cargo test --release --test end_to_end curb_dropoff::coarse_tire_drops_off_the_curb_implicit -- --ignored --nocapture`.
#[test]
#[ignore = "minutes: an implicit tire run (decks/paper/tire/README.md)"]
fn coarse_tire_drops_off_the_curb_implicit_as_explicit() {
    // 1.1 m/s is measured by hand (decks/paper/tire/README.md, "Session 12"), not here: the
    // C3D8H model's bounce at that speed is nearly critically damped (the hub rises 7 mm
    // after the first trough and does not fall 5 mm again), so the bounce checks, made for
    // the 2.4 m/s impact, have no second trough or peak to measure.
    let speed = 2.4;
    let (_dir, odb) = run_short_implicit(speed);
    let implicit = measure(&odb, "implicit 2.4 m/s", speed);
    implicit.check_physics();
    let (_dir, odb) = run_short(speed);
    let explicit = measure(&odb, "explicit 2.4 m/s", speed);
    explicit.check_physics();
    eprintln!(
            "{speed} m/s, implicit - explicit: drop {:+.4} m, mean reaction {:+.2} %, A3 attenuation {:.3} vs {:.3}, peak reaction {:.0} vs {:.0} N, ALLCD over ROLL {:.1} vs {:.1} J",
            implicit.drop - explicit.drop,
            100.0 * (implicit.mean_reaction / explicit.mean_reaction - 1.0),
            implicit.bounce.attenuation,
            explicit.bounce.attenuation,
            implicit.peak_reaction,
            explicit.peak_reaction,
            implicit.allcd_roll,
            explicit.allcd_roll
        );
    assert!(
        (implicit.drop - explicit.drop).abs() < 0.01,
        "{speed} m/s: settled drop: implicit {} m, explicit {} m",
        implicit.drop,
        explicit.drop
    );
    assert!(
        (implicit.mean_reaction / explicit.mean_reaction - 1.0).abs() < 0.03,
        "{speed} m/s: mean reaction over the first bounce: implicit {} N, explicit {} N",
        implicit.mean_reaction,
        explicit.mean_reaction
    );
    assert!(
        (implicit.peak_reaction / explicit.peak_reaction - 1.0).abs() < 0.2,
        "{speed} m/s: peak road reaction: implicit {} N, explicit {} N",
        implicit.peak_reaction,
        explicit.peak_reaction
    );
}
