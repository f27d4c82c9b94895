//! The neighbour structures on any positions: clustered, coincident, on periodic seams and
//! cell faces, at the domain's edge, in domains from 1e-30 to 1e30 wide. The cell list, its
//! fixed-capacity variant and the pair list must find exactly the pairs a brute-force search
//! finds (up to rounding at the radius itself), or refuse with a typed error and leave the
//! particles as they were.

use crate::input::Input;
use nalgebra::SVector;
use sphi::particles::Fixed;
use sphi::{CellList, Domain, Error, Neighbours, PairList, Par, Particles, PointNeighbours};

/// Checks one case drawn from `data` (panics on a broken promise).
pub fn check(data: &[u8]) {
    let mut u = Input::new(data);
    match u.below(3) {
        0 => run::<1>(&mut u),
        1 => run::<2>(&mut u),
        _ => run::<3>(&mut u),
    }
}

/// Relative slack at the radius, beside the rounding of the coordinates (see [`compare`]).
const SLACK: f64 = 1e-9;

fn run<const D: usize>(u: &mut Input) {
    let scale = 10f64.powf(60.0 * u.unit() - 30.0);
    let mut lo = [0.0; D];
    let mut hi = [0.0; D];
    let mut periodic = [false; D];
    for a in 0..D {
        lo[a] = match u.byte() % 3 {
            0 => 0.0,
            1 => -0.5 * scale,
            _ => scale * u.magnitude(-3.0, 6.0),
        };
        hi[a] = lo[a] + scale * (0.25 + u.unit());
        periodic[a] = u.flag();
    }
    let Ok(domain) = Domain::new(lo, hi, periodic) else {
        return; // a box too thin for its offset (lo + L == lo): refused, nothing to search
    };
    let shortest = (0..D)
        .map(|a| domain.length(a))
        .fold(f64::INFINITY, f64::min);
    let radius = shortest
        * match u.byte() % 4 {
            0 => 0.5 * u.unit(),
            1 => 0.5,
            2 => 0.6 * u.unit() + 0.01, // may be too long for a periodic axis
            _ => u.magnitude(-8.0, -1.0).abs(),
        };
    let n = u.below(48);
    let mode = u.byte() % 5;
    let centre: SVector<f64, D> = SVector::from_fn(|a, _| lo[a] + domain.length(a) * u.unit());
    let mut p = Particles::<f64, D>::new();
    for k in 0..n {
        let x = SVector::<f64, D>::from_fn(|a, _| {
            let len = domain.length(a);
            match mode {
                0 => lo[a] + len * u.unit(),
                1 => centre[a] + radius * 1e-12 * u.unit(),
                2 => centre[a],
                3 => match u.byte() % 4 {
                    // Seams and cell faces: the box's ends and multiples of the radius.
                    0 => lo[a],
                    1 => hi[a],
                    _ => (lo[a] + radius * u.below(64) as f64).min(hi[a]),
                },
                _ => {
                    // Outside the box: wrapped on periodic axes, refused on the others.
                    lo[a] + len * (3.0 * u.unit() - 1.0)
                }
            }
        });
        // The pressure column carries the particle's identity through the sorting.
        if p.push(x, SVector::zeros(), 1.0, 1.0, k as f64).is_err() {
            return;
        }
    }
    let before = p.clone();
    let mut cells = CellList::<f64, D>::new();
    if let Err(e) = cells.rebuild(&mut p, &domain, radius) {
        assert!(
            matches!(
                e,
                Error::PeriodicAxisTooShort { .. }
                    | Error::OutsideDomain { .. }
                    | Error::InvalidParameter { .. }
                    | Error::CapacityExceeded { .. }
            ),
            "unexpected refusal {e}"
        );
        assert!(
            same(&p, &before),
            "a refused rebuild moved the particles ({e})"
        );
        return;
    }
    assert_eq!(cells.built_for(), n);
    for i in 0..n {
        for a in 0..D {
            let x = p.x()[i][a];
            assert!(
                x >= lo[a] && x <= hi[a],
                "particle {i} at {x:e} outside [{:e}, {:e}]",
                lo[a],
                hi[a]
            );
        }
    }
    let found = lists(&cells, p.x());
    for (i, list) in found.iter().enumerate() {
        compare(&domain, p.x(), p.x()[i], Some(i), radius, list);
    }
    // A query at an arbitrary point finds what the brute force finds there.
    let point =
        SVector::<f64, D>::from_fn(|a, _| lo[a] + domain.length(a) * (1.4 * u.unit() - 0.2));
    let mut near = Vec::new();
    cells
        .for_each_near(p.x(), &point, |j, r, d| near.push((j, r, d)))
        .unwrap();
    let mut wrapped = point;
    domain.wrap(&mut wrapped);
    if (0..D).all(|a| periodic[a] || (point[a] >= lo[a] && point[a] <= hi[a])) {
        compare(&domain, p.x(), wrapped, None, radius, &near);
    }
    // The pair list replays the cell list, pair for pair.
    let mut pairs = PairList::<f64, D>::new();
    pairs.rebuild(Par::Seq, &cells, p.x()).unwrap();
    assert_eq!(
        lists(&pairs, p.x()),
        found,
        "the pair list differs from the cell list"
    );
    // Fixed capacity: the same lists, or a typed refusal that leaves everything as it was.
    let mut q = before.clone();
    let mut fixed = CellList::<f64, D, Fixed<32>, Fixed<64>>::default();
    match fixed.rebuild(&mut q, &domain, radius) {
        Ok(()) => {
            let ids = |s: &Particles<f64, D>| s.p().to_vec();
            assert_eq!(ids(&q), ids(&p), "fixed and heap lists sort differently");
            assert_eq!(lists(&fixed, q.x()), found, "fixed-capacity list differs");
        }
        Err(Error::CapacityExceeded { .. }) => {
            assert!(
                same(&q, &before),
                "a refused fixed rebuild moved the particles"
            );
            assert_eq!(fixed.built_for(), 0);
        }
        Err(e) => panic!("fixed-capacity list: unexpected refusal {e}"),
    }
}

type List<const D: usize> = Vec<(usize, SVector<f64, D>, f64)>;

fn lists<const D: usize, N: Neighbours<f64, D>>(nb: &N, x: &[SVector<f64, D>]) -> Vec<List<D>> {
    (0..x.len())
        .map(|i| {
            let mut v = Vec::new();
            nb.for_each(x, i, |j, r, d| v.push((j, r, d))).unwrap();
            v
        })
        .collect()
}

/// `got`, the neighbours of `xi` (particle `i`, or a query point), against the brute force.
/// `tol` is the absolute rounding of a separation in this box (a few ulps of its largest
/// coordinate): pairs that close to the radius may fall on either side of it.
fn compare<const D: usize>(
    domain: &Domain<f64, D>,
    x: &[SVector<f64, D>],
    xi: SVector<f64, D>,
    i: Option<usize>,
    radius: f64,
    got: &List<D>,
) {
    let extent = (0..D)
        .map(|a| domain.lo()[a].abs().max(domain.hi()[a].abs()))
        .fold(0.0, f64::max);
    let tol = 16.0 * f64::EPSILON * extent + SLACK * radius;
    let mut seen = vec![false; x.len()];
    for &(j, r, d) in got {
        assert!(!seen[j], "{i:?}: neighbour {j} listed twice");
        seen[j] = true;
        assert!(
            (d - r.norm()).abs() <= 1e-12 * radius,
            "{i:?}, {j}: |r| {d:e} vs {:e}",
            r.norm()
        );
        assert!(
            d < radius + tol,
            "{i:?}: {j} at {d:e} beyond the radius {radius:e}"
        );
        // The separation is the minimum image.
        let brute = domain.separation(&xi, &x[j]);
        assert!(
            (brute - r).norm() <= tol,
            "{i:?}, {j}: r {r:?} vs {brute:?}"
        );
    }
    for j in 0..x.len() {
        let d = domain.separation(&xi, &x[j]).norm();
        if d < radius - tol {
            assert!(seen[j], "{i:?}: neighbour {j} at {d:e} < {radius:e} missed");
        }
    }
}

fn same<const D: usize>(a: &Particles<f64, D>, b: &Particles<f64, D>) -> bool {
    a.x() == b.x() && a.p() == b.p() && a.len() == b.len()
}
