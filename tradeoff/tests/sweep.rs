//! The sweep harness on a tiny grid (seconds): well-formed rows, a non-empty Pareto set, and a
//! failed point recorded as such rather than dropped.

use sphi_tradeoff::{Outcome, Point, Variant, mark_pareto, static_case, vortex};

fn point(
    case: &'static str,
    order: usize,
    model: &'static str,
    n: usize,
    outcome: Outcome,
) -> Point {
    Point {
        case,
        filter: "wendland-c6",
        order,
        model,
        hdx: 3.0,
        resolution: n,
        outcome,
        pareto: false,
    }
}

#[test]
fn static_rows_are_well_formed_and_the_order_pays_on_the_lattice() {
    // D(u|φ) on the lattice: SPH-i n = 2 beats n = 1 at the same h/Δx (docs/accuracy.md).
    let e = |o: &Outcome| match o {
        Outcome::Done(c) => {
            assert!(c.error.is_finite() && c.error > 0.0, "{c:?}");
            assert!(
                c.step_seq > 0.0 && c.step_par > 0.0 && c.steps_per_time == 1.0,
                "{c:?}"
            );
            assert!(c.neighbours > 20.0, "{c:?}");
            c.error
        }
        Outcome::Failed(why) => panic!("{why}"),
    };
    let n1 = e(&static_case::<sphi::WendlandC6, 2, 1, f64>(
        24, 3.0, false, false, 0.0,
    ));
    let n2 = e(&static_case::<sphi::WendlandC6, 2, 2, f64>(
        24, 3.0, false, false, 0.0,
    ));
    assert!(n2 < n1, "n = 2 {n2:e} against n = 1 {n1:e}");
    // f32 through the same generic harness.
    let single = e(&static_case::<sphi::WendlandC6, 2, 1, f32>(
        24, 3.0, false, false, 0.0,
    ));
    assert!((single - n1).abs() < 1e-3, "{single} vs {n1}");
}

#[test]
fn failed_points_are_kept_and_the_pareto_set_is_not_empty() {
    let t_end = 0.02;
    let mut points = vec![
        point(
            "vortex",
            0,
            "textbook",
            16,
            vortex::<sphi::WendlandC6, 0>(Variant::Textbook, 16, 1.5, t_end, 1, false),
        ),
        point(
            "vortex",
            1,
            "sph-i ordered",
            16,
            vortex::<sphi::WendlandC6, 1>(Variant::Ordered, 16, 3.0, t_end, 1, false),
        ),
        // h/Δx = 6 at N = 8: the support (12 Δx) does not fit the periodic box twice.
        point(
            "vortex",
            1,
            "sph-i ordered",
            8,
            vortex::<sphi::WendlandC6, 1>(Variant::Ordered, 8, 6.0, t_end, 1, false),
        ),
    ];
    match &points[2].outcome {
        Outcome::Failed(why) => assert!(why.contains("periodic axis"), "{why}"),
        o => panic!("expected a failure, got {o:?}"),
    }
    for p in &points[..2] {
        let c = p.cost().expect("ran");
        assert!(c.error.is_finite() && c.error < 0.1, "{p:?}");
        assert!(c.steps_per_time > 0.0 && c.per_time_seq() > 0.0, "{p:?}");
        assert!(c.cfl_max.is_nan(), "not asked for");
    }
    mark_pareto(&mut points);
    assert!(points.iter().any(|p| p.pareto), "empty Pareto set");
    assert!(!points[2].pareto, "a failed point is never on the front");
    assert_eq!(points.len(), 3, "nothing dropped");
}

#[test]
fn pareto_marks_exactly_the_undominated_points() {
    use sphi_tradeoff::Cost;
    let c = |error: f64, t: f64| {
        Outcome::Done(Cost {
            error,
            step_seq: t,
            step_par: t,
            steps_per_time: 1.0,
            neighbours: 1.0,
            cfl_max: f64::NAN,
        })
    };
    let mut points = vec![
        point("vortex", 0, "a", 1, c(1e-2, 1.0)),
        point("vortex", 0, "b", 1, c(1e-3, 2.0)),
        point("vortex", 0, "c", 1, c(2e-2, 3.0)), // dominated by a
        point("vortex", 0, "d", 1, c(1e-3, 2.5)), // dominated by b
        point("static", 0, "e", 1, c(1.0, 100.0)), // alone in its case
        point("vortex", 0, "f", 1, Outcome::Failed("unstable".into())),
    ];
    mark_pareto(&mut points);
    let marked: Vec<bool> = points.iter().map(|p| p.pareto).collect();
    assert_eq!(marked, [true, true, false, false, true, false]);
}
