//! Gate on the Seizinger/Wada model against the original C++ code of that model
//! (`reference_inputs/dustsimulation/`: recorded results of the DustSimulation code on exact
//! initial states of two 325 + 325-monomer pairs; README there). dustmd runs the same protocol
//! (`dustmd::experiment::dustsimulation`) with `seizinger_silicate` and the original's twisting
//! shear G/2, and must reproduce every recorded column within the tolerances below.
//!
//! Tolerances and why (measured with this code: dustmd at dt and at dt/2, and against the
//! recording):
//! - outcome, fragment sizes, contacts at t = 0 and at the end, contacts created and broken,
//!   stop reason: exact (integers and words).
//! - first touch: the recorded times are multiples of 1e-8 s (the original's check grid), so
//!   dustmd's time rounded up to that grid must equal them.
//! - end time: the same 0.1 µs check grid and the same 2 µs hold: equal to 1e-9 relative.
//! - e_v and e with rotation: 5e-4 relative. The codes differ in the damping rate: the
//!   original uses the backward difference (δ_n − δ_{n−1})/dt, dustmd the exact δ̇ — a
//!   first-order-in-dt difference. Halving dt in dustmd moves e_v by up to 2.5e-4 (0.02 m/s);
//!   the tolerance is twice that. Measured against the recording: ≤ 3.2e-5.
//! - damping channel at 2 µs: 1e-2 relative: halving dt moves it by up to 9.4e-3 (0.1 m/s).
//!   Measured: ≤ 7.5e-4.
//! - contact (make/break) channel at 2 µs: 0.02 F_c δ_c per contact made or broken by then.
//!   dustmd books systematically more, by 0.0026–0.0104 F_c δ_c per make/break event in all
//!   five cases (0.5–1.8 %), while halving dt moves the channel by at most 0.64 %: a documented,
//!   not yet explained difference in the energy booked at one make or break; the tolerance is
//!   twice the largest per-event difference, and the gate catches any change beyond it.
//! - sliding and twisting channels: recorded 0 (no slip); dustmd's below 1e-6 of the impact
//!   energy (o4 at 0.05 m/s books −7.9e-7 F_c δ_c of sliding readjustment, 1.3e-8 of E_in).
//! - rolling channel: recorded 0 except o4 at 0.05 m/s (rolling slip, 15.7 F_c δ_c): relative
//!   ROLLING_REL, see there.

use dustmd::channel::Channel;
use dustmd::contact::TwistShear;
use dustmd::experiment::dustsimulation::{run, scene, DT};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

const E_REL: f64 = 5e-4;
const DAMPING_REL: f64 = 1e-2;
/// F_c δ_c per contact made or broken (see above).
const CONTACT_PER_EVENT: f64 = 0.02;
/// Rolling slip of o4 at 0.05 m/s (the only case with it): halving dt moves it by 5.2e-4
/// (15.7328 → 15.7245 F_c δ_c), a first-order dt effect like the backward-difference damping;
/// twice that. Measured against the recording: 3.3e-4.
const ROLLING_REL: f64 = 1e-3;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/dustsimulation")
}

/// The recorded row of `data_file` as column → text.
fn recorded(data_file: &str) -> HashMap<String, String> {
    let text = std::fs::read_to_string(dir().join("results.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let head = rd.headers().unwrap().clone();
    for r in rd.records() {
        let r = r.unwrap();
        let row: HashMap<String, String> = head
            .iter()
            .zip(r.iter())
            .map(|(h, v)| (h.to_string(), v.to_string()))
            .collect();
        if row["data_file"] == data_file {
            return row;
        }
    }
    panic!("{data_file} not in results.csv");
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn check(data_file: &str) {
    let want = recorded(data_file);
    let f = |k: &str| -> f64 {
        want[k]
            .parse()
            .unwrap_or_else(|_| panic!("{k} = {}", want[k]))
    };
    let u = |k: &str| -> u64 { want[k].parse().unwrap() };
    assert_eq!(f("dt_s"), DT);
    let sc = scene(&dir().join(data_file), TwistShear::Half).unwrap();
    let got = run(&sc, DT).unwrap();
    eprintln!("{data_file}: {}", serde_json::to_string(&got).unwrap());
    let what = |k: &str| format!("{data_file}: {k}: dustmd {got:?}, recorded {}", want[k]);
    assert_eq!(got.outcome, want["outcome"], "{}", what("outcome"));
    assert_eq!(got.stop, want["stop"], "{}", what("stop"));
    assert_eq!(
        (got.s1 as u64, got.s2 as u64),
        (u("s1"), u("s2")),
        "{}",
        what("s1")
    );
    assert_eq!(
        got.contacts_t0 as u64,
        u("contacts_t0"),
        "{}",
        what("contacts_t0")
    );
    assert_eq!(
        got.contacts_end as u64,
        u("contacts_end"),
        "{}",
        what("contacts_end")
    );
    assert_eq!(
        (got.created, got.broken),
        (u("created"), u("broken")),
        "{}",
        what("created")
    );
    let grid = 1e-8;
    let touch = (got.t_first_touch / grid - 1e-9).ceil() * grid;
    assert!(
        rel(touch, f("t_first_touch_s")) < 1e-9,
        "{}",
        what("t_first_touch_s")
    );
    assert!(rel(got.t_end, f("t_end_s")) < 1e-9, "{}", what("t_end_s"));
    assert!(
        rel(got.e_in_fcdc, f("E_in_FcDc")) < 1e-6,
        "{}",
        what("E_in_FcDc")
    );
    if got.outcome == "bounce" {
        assert!(rel(got.e_v, f("e_v")) < E_REL, "{}", what("e_v"));
        assert!(
            rel(got.e_incl_rot, f("e_incl_rot")) < E_REL,
            "{}",
            what("e_incl_rot")
        );
    }
    let d = got.t2us;
    // contact events by 2 µs: the inter-body contacts made and broken (all of them here)
    let events = (got.created + got.broken) as f64;
    assert!(
        (d[Channel::Hysteresis] - f("t2us_contact")).abs() < CONTACT_PER_EVENT * events,
        "{}",
        what("t2us_contact")
    );
    assert!(
        rel(d[Channel::Damping], f("t2us_damping")) < DAMPING_REL,
        "{}",
        what("t2us_damping")
    );
    for (k, x) in [
        ("t2us_sliding", d[Channel::Sliding]),
        ("t2us_twisting", d[Channel::Twisting]),
    ] {
        assert_eq!(
            f(k),
            0.0,
            "{data_file}: the recording has {k} slip: extend this gate"
        );
        assert!(x.abs() < 1e-6 * got.e_in_fcdc, "{}", what(k));
    }
    if f("t2us_rolling") == 0.0 {
        assert!(
            d[Channel::Rolling].abs() < 1e-6 * got.e_in_fcdc,
            "{}",
            what("t2us_rolling")
        );
    } else {
        assert!(
            rel(d[Channel::Rolling], f("t2us_rolling")) < ROLLING_REL,
            "{}",
            what("t2us_rolling")
        );
    }
}

#[test]
fn primary_pair_bounces_at_0_02_m_s_as_the_original_code() {
    check("ds_pair_v0.02.data");
}

#[test]
fn primary_pair_bounces_at_0_05_m_s_as_the_original_code() {
    check("ds_pair_v0.05.data");
}

#[test]
fn primary_pair_bounces_at_0_1_m_s_as_the_original_code() {
    check("ds_pair_v0.1.data");
}

#[test]
fn o4_pair_sticks_at_0_02_m_s_as_the_original_code() {
    check("ds_pair_o4_v0.02.data");
}

#[test]
fn o4_pair_sticks_with_rolling_slip_at_0_05_m_s_as_the_original_code() {
    check("ds_pair_o4_v0.05.data");
}
