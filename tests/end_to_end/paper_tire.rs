//! The paper's nonrolling tire test (Song et al. 2008, "Nonrolling Simulations") on the
//! coarse variant of `decks/paper/tire/nonrolling.inp`: the 380/85R24 tire of
//! `make_tire.py` (12 × 2 × 24 C3D8H elements, carcass and belt `*REBAR`, the rim closing an
//! air `*FLUID CAVITY`, rigid ground in frictional contact), inflated to 160 kPa, then one
//! 5 Hz hub cycle of 40 mm with `*HYSTERESIS`. The full-size deck runs the same steps on a
//! finer mesh (decks/paper/tire/README.md).

use tread::output::Odb;

const PRESSURE: f64 = 160.0e3;
const AMBIENT: f64 = 101325.0;

fn run_coarse() -> (tempfile::TempDir, Odb) {
    crate::common::run_paper_tire_deck(
        "nonrolling.inp",
        ("tire_mesh.inp", "tire_mesh_coarse.inp"),
        vec![("freq".into(), "5".into()), ("cycles".into(), "1".into())],
    )
}

/// Requirement (what tread must do, item 2): inflation through the fluid cavity, contact
/// with the rigid ground, rebar, hysteresis, in one static general run. Checks:
/// - the cavity reaches the prescribed pressure, and once closed obeys Boyle's law
///   (p + p_A) V = const to 1e-6 at every increment of the loading step;
/// - the hub and the ground carry the same vertical load (the contact force transfer):
///   RF3@HUB + RF3@GROUNDREF = 0 to 1e-3 of the peak;
/// - the load rises monotonically with the hub travel on loading, to a peak within the
///   plausible range for this size at 160 kPa (5-30 kN at 39 mm);
/// - the loop is open (hysteresis): the load on unloading is below the load on loading at
///   the same travel, and the energy balance of the static run holds (|ETOTAL| < 1 % of
///   ALLWK), ALLCD growing over the cycle.
#[test]
fn coarse_tire_inflates_and_loops_against_the_ground() {
    let (_dir, odb) = run_coarse();
    let p = odb.history("PCAV@CAVREF").unwrap();
    let v = odb.history("CVOL@CAVREF").unwrap();
    let ground = odb.history("RF3@GROUNDREF").unwrap();
    let hub = odb.history("RF3@HUB").unwrap();
    let u = odb.history("U3@HUB_NODE").unwrap();
    // Inflation ends at t = 1.
    let inflated = p
        .total_time
        .iter()
        .rposition(|&t| t <= 1.0 + 1e-12)
        .unwrap();
    assert!((p.value[inflated] / PRESSURE - 1.0).abs() < 1e-9);
    assert!(
        v.value[inflated] > v.value[0],
        "the cavity grows when inflated"
    );
    let boyle = (p.value[inflated] + AMBIENT) * v.value[inflated];
    for k in inflated..p.value.len() {
        let b = (p.value[k] + AMBIENT) * v.value[k];
        assert!(
            (b / boyle - 1.0).abs() < 1e-6,
            "Boyle at {}: {b} vs {boyle}",
            p.total_time[k]
        );
    }
    let peak = ground.value.iter().fold(0.0f64, |m, &f| m.max(f));
    assert!(peak > 5.0e3 && peak < 30.0e3, "peak load {peak} N");
    for k in 0..ground.value.len() {
        let sum = ground.value[k] + hub.value[k];
        assert!(
            sum.abs() < 1e-3 * peak,
            "at {}: ground {} hub {}",
            ground.total_time[k],
            ground.value[k],
            hub.value[k]
        );
    }
    // Loading and unloading branches of the cycle.
    let deepest = (inflated..u.value.len())
        .min_by(|&a, &b| u.value[a].total_cmp(&u.value[b]))
        .unwrap();
    for k in inflated + 1..deepest {
        assert!(
            ground.value[k] >= ground.value[k - 1] - 1e-6 * peak,
            "load falls while loading at {}",
            ground.total_time[k]
        );
    }
    let load_at = |range: std::ops::Range<usize>, travel: f64| -> f64 {
        // Linear interpolation of the load at hub travel `travel` on one branch.
        let idx: Vec<usize> = range.collect();
        for w in idx.windows(2) {
            let (a, b) = (u.value[w[0]], u.value[w[1]]);
            if (a - travel) * (b - travel) <= 0.0 && a != b {
                let s = (travel - a) / (b - a);
                return ground.value[w[0]] + s * (ground.value[w[1]] - ground.value[w[0]]);
            }
        }
        panic!("travel {travel} not on the branch");
    };
    let mid = 0.5 * u.value[deepest];
    let loading = load_at(inflated..deepest + 1, mid);
    let unloading = load_at(deepest..u.value.len(), mid);
    assert!(
        unloading < 0.95 * loading,
        "no hysteresis: {loading} N loading, {unloading} N unloading at {mid} m"
    );
    let energies = odb.energies().unwrap();
    let last = energies.energies.last().unwrap();
    assert!(
        last.etotal.abs() < 1e-2 * last.allwk.abs(),
        "ETOTAL {} vs ALLWK {}",
        last.etotal,
        last.allwk
    );
    let at_inflated = &energies.energies[inflated];
    assert!(
        last.allcd > at_inflated.allcd,
        "creep dissipation over the cycle"
    );
    eprintln!(
        "peak {peak:.1} N at {:.4} m; {loading:.1} N loading, {unloading:.1} N unloading at {mid:.4} m; ALLCD {:.2} J over the cycle; p {:.0} -> {:.0} Pa",
        u.value[deepest],
        last.allcd - at_inflated.allcd,
        p.value[inflated],
        p.value.iter().fold(0.0f64, |m, &x| m.max(x))
    );
}
