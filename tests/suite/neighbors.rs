//! The cell list against brute-force O(N²) search; the pair and Verlet lists against the cell
//! list (and the Verlet list against brute force after moves); reordering, periodic images, and
//! rejected input.

use nalgebra::SVector;
use proptest::prelude::*;
use sphi::particles::Fixed;
use sphi::{
    CellList, Domain, Error, Neighbours, PairList, Par, Particles, PointNeighbours, Quantity,
    VerletList,
};

/// Brute force with the minimum-image convention (unique for L ≥ 2R).
fn brute<const D: usize>(
    x: &[SVector<f64, D>],
    dom: &Domain<f64, D>,
    i: usize,
    radius: f64,
) -> Vec<(usize, SVector<f64, D>)> {
    let mut v: Vec<_> = (0..x.len())
        .filter_map(|j| {
            let r = dom.separation(&x[i], &x[j]);
            (r.norm() < radius).then_some((j, r))
        })
        .collect();
    v.sort_by_key(|p| p.0);
    v
}

fn check<const D: usize>(
    raw: &[[f64; 3]],
    lo: [f64; 3],
    len: [f64; 3],
    periodic: [bool; 3],
    rfrac: f64,
    cells_per_radius: usize,
) {
    let lo: [f64; D] = core::array::from_fn(|a| lo[a]);
    let hi: [f64; D] = core::array::from_fn(|a| lo[a] + len[a]);
    let periodic: [bool; D] = core::array::from_fn(|a| periodic[a]);
    let dom = Domain::new(lo, hi, periodic).unwrap();
    // Periodic axes need L ≥ 2R.
    let lmin = (0..D).map(|a| len[a]).fold(f64::INFINITY, f64::min);
    let radius = rfrac * lmin * 0.5;
    let mut p = Particles::<f64, D>::new();
    for (k, c) in raw.iter().enumerate() {
        // positions inside the box, plus out-of-box ones on periodic axes
        let x = SVector::<f64, D>::from_fn(|a, _| {
            let t = if periodic[a] { c[a] * 3.0 - 1.0 } else { c[a] };
            lo[a] + t * len[a]
        });
        p.push(x, SVector::zeros(), 1.0 + k as f64, 1.0, k as f64)
            .unwrap();
    }
    let masses_before: Vec<f64> = {
        let mut m = p.m().to_vec();
        m.sort_by(f64::total_cmp);
        m
    };
    let mut cells = CellList::<f64, D>::new();
    cells.set_cells_per_radius(cells_per_radius).unwrap();
    cells.rebuild(&mut p, &dom, radius).unwrap();
    // Reordering is a permutation that carries every column along.
    let mut m = p.m().to_vec();
    m.sort_by(f64::total_cmp);
    assert_eq!(m, masses_before);
    for i in 0..p.len() {
        assert_eq!(p.p()[i], p.m()[i] - 1.0, "columns permuted together");
        for a in 0..D {
            assert!(
                p.x()[i][a] >= lo[a] && p.x()[i][a] <= hi[a],
                "wrapped into the box"
            );
        }
    }
    let mut pairs = PairList::<f64, D>::new();
    pairs.rebuild(Par::Seq, &cells, p.x()).unwrap();
    // Built in parallel blocks (count, then fill) it stores the rows of the serial one-pass
    // build.
    #[cfg(feature = "rayon")]
    {
        let rows = |list: &PairList<f64, D>| {
            (0..p.len())
                .map(|i| {
                    let mut row = Vec::new();
                    list.for_each(p.x(), i, |j, r, d| row.push((j, r, d)))
                        .unwrap();
                    row
                })
                .collect::<Vec<_>>()
        };
        let mut parallel = PairList::<f64, D>::new();
        parallel
            .rebuild(Par::Rayon { block: 7 }, &cells, p.x())
            .unwrap();
        assert_eq!(
            rows(&parallel),
            rows(&pairs),
            "pair list built in parallel blocks"
        );
    }
    for i in 0..p.len() {
        let want = brute(p.x(), &dom, i, radius);
        let mut got = Vec::new();
        cells
            .for_each(p.x(), i, |j, r, d| {
                assert!((d - r.norm()).abs() <= 1e-15 * radius);
                got.push((j, r));
            })
            .unwrap();
        let mut replay = Vec::new();
        pairs
            .for_each(p.x(), i, |j, r, d| replay.push((j, r, d)))
            .unwrap();
        assert_eq!(replay.len(), got.len());
        for (a, b) in replay.iter().zip(&got) {
            assert_eq!((a.0, a.1), *b, "pair list replays the cell list in order");
        }
        got.sort_by_key(|q| q.0);
        assert_eq!(got.len(), want.len(), "particle {i}: neighbour count");
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(g.0, w.0);
            assert!(
                (g.1 - w.1).norm() <= 1e-12 * radius,
                "r_ij of ({i}, {})",
                g.0
            );
        }
    }
    check_verlet(&cells, p.x(), &dom, radius);
    check_moved_cells(&cells, p.x(), &dom, radius);
}

/// After moves that its own check accepts, the cell list still visits every pair within the
/// support: the culling of stencil cells by their distance leaves room for the slack. Two
/// supports: 0.8 R (every particle 0.0999 R per axis), and R itself, with moves of just under
/// the slack (k·e − R)/2 the grid leaves per axis (k cells of edge e reach R), which is where
/// the culling has the least room.
fn check_moved_cells<const D: usize>(
    cells: &CellList<f64, D>,
    x: &[SVector<f64, D>],
    dom: &Domain<f64, D>,
    radius: f64,
) {
    let edge: [f64; D] = core::array::from_fn(|a| dom.length(a) / cells.cells()[a] as f64);
    let slack: [f64; D] = core::array::from_fn(|a| {
        let k = (radius / edge[a] * (1.0 - 1e-12)).ceil().max(1.0);
        0.5 * (k * edge[a] - radius)
    });
    for (support, step) in [(0.8 * radius, [0.0999 * radius; D]), (radius, slack)] {
        let moved: Vec<SVector<f64, D>> = x
            .iter()
            .enumerate()
            .map(|(k, xk)| {
                let d = SVector::<f64, D>::from_fn(|a, _| {
                    (1.3 * k as f64 + 0.7 * a as f64).cos().signum() * 0.999 * step[a]
                });
                xk + d
            })
            .collect();
        cells.check_positions(&moved, support).unwrap();
        for i in 0..x.len() {
            let mut got = Vec::new();
            cells
                .for_each(&moved, i, |j, r, _| got.push((j, r)))
                .unwrap();
            for (j, r) in brute(&moved, dom, i, support) {
                let found = got.iter().find(|g| g.0 == j);
                let found =
                    found.unwrap_or_else(|| panic!("moved pair ({i}, {j}) within {support}"));
                assert!((found.1 - r).norm() <= 1e-12 * radius, "r_ij of ({i}, {j})");
            }
        }
    }
}

/// The Verlet list replays the cell list (same pairs, same order, same r_ij to the bit) where
/// it was built, and after moves of up to half its skin finds every pair within the support
/// (brute force at the moved positions), with their separations.
fn check_verlet<const D: usize>(
    cells: &CellList<f64, D>,
    x: &[SVector<f64, D>],
    dom: &Domain<f64, D>,
    radius: f64,
) {
    let mut verlet = VerletList::<f64, D>::new();
    verlet.rebuild(Par::Seq, cells, x, dom).unwrap();
    assert!(verlet.built_at(x));
    for i in 0..x.len() {
        assert_eq!(
            visits(cells, x, i),
            visits(&verlet, x, i),
            "particle {i}: the cell list's pairs, in its order"
        );
    }
    let support = 0.8 * radius;
    let allowed = verlet.allowed_move(support);
    assert!((allowed - 0.1 * radius).abs() <= 1e-15 * radius);
    // Moves of length just under `allowed`, in directions that vary from particle to particle.
    let moved: Vec<SVector<f64, D>> = x
        .iter()
        .enumerate()
        .map(|(k, xk)| {
            let d = SVector::<f64, D>::from_fn(|a, _| (1.7 * k as f64 + 2.3 * a as f64).sin());
            xk + d * (0.999 * allowed / d.norm().max(1e-300))
        })
        .collect();
    verlet.check_positions(&moved, support).unwrap();
    check_within(cells, x);
    check_within(&verlet, x);
    check_within(&verlet, &moved);
    for i in 0..x.len() {
        let mut got = Vec::new();
        verlet
            .for_each(&moved, i, |j, r, d| {
                assert_eq!(d, r.dot(&r).sqrt());
                assert!(d < radius);
                got.push((j, r));
            })
            .unwrap();
        for (j, r) in brute(&moved, dom, i, support) {
            let found = got.iter().find(|g| g.0 == j);
            let found = found.unwrap_or_else(|| panic!("pair ({i}, {j}) within the support"));
            assert!((found.1 - r).norm() <= 1e-12 * radius, "r_ij of ({i}, {j})");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn cell_list_matches_brute_force(
        raw in prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 1..160),
        lo in prop::array::uniform3(-2.0f64..2.0),
        len in prop::array::uniform3(0.5f64..3.0),
        periodic in prop::array::uniform3(any::<bool>()),
        rfrac in 0.05f64..1.0,
        cells_per_radius in 1usize..=3,
    ) {
        check::<1>(&raw, lo, len, periodic, rfrac, cells_per_radius);
        check::<2>(&raw, lo, len, periodic, rfrac, cells_per_radius);
        check::<3>(&raw, lo, len, periodic, rfrac, cells_per_radius);
    }
}

#[test]
fn bad_positions_are_rejected_and_leave_the_particles_alone() {
    let dom = Domain::new([0.0, 0.0], [1.0, 1.0], [false, true]).unwrap();
    let mut p = Particles::<f64, 2>::new();
    for k in 0..5 {
        p.push(
            nalgebra::Vector2::new(0.1 * k as f64, 0.5),
            SVector::zeros(),
            1.0,
            1.0,
            0.0,
        )
        .unwrap();
    }
    p.columns_mut().x[3] = nalgebra::Vector2::new(1.5, 0.5); // outside the non-periodic axis 0
    let before = p.x().to_vec();
    let mut cells = CellList::<f64, 2>::new();
    assert_eq!(
        cells.rebuild(&mut p, &dom, 0.2),
        Err(Error::OutsideDomain {
            index: 3,
            axis: 0,
            coordinate: 1.5
        })
    );
    assert_eq!(p.x(), &before[..]);
    p.columns_mut().x[3] = nalgebra::Vector2::new(0.5, f64::NAN);
    assert_eq!(
        cells.rebuild(&mut p, &dom, 0.2),
        Err(Error::NonFinite {
            quantity: Quantity::Position,
            index: 3
        })
    );
    p.columns_mut().x[3] = nalgebra::Vector2::new(0.5, 7.25); // periodic axis: wrapped, fine
    cells.rebuild(&mut p, &dom, 0.2).unwrap();
    assert!(matches!(
        cells.rebuild(&mut p, &dom, 0.6),
        Err(Error::PeriodicAxisTooShort { axis: 1, .. })
    ));
    for r in [0.0, -1.0, f64::NAN] {
        assert!(cells.rebuild(&mut p, &dom, r).is_err());
    }
    assert!(Domain::new([0.0], [0.0], [false]).is_err());
}

#[test]
fn fixed_capacity_overflow_is_an_error_not_a_drop() {
    let dom = Domain::<f64, 2>::unit_periodic();
    let mut p = Particles::<f64, 2, Fixed<16>>::default();
    for k in 0..16 {
        let x = nalgebra::Vector2::new((k % 4) as f64 * 0.25, (k / 4) as f64 * 0.25);
        p.push(x, SVector::zeros(), 1.0, 1.0, 0.0).unwrap();
    }
    assert!(matches!(
        p.push(SVector::zeros(), SVector::zeros(), 1.0, 1.0, 0.0),
        Err(Error::CapacityExceeded {
            capacity: 16,
            required: 17,
            ..
        })
    ));
    assert_eq!(p.len(), 16);
    // 16 particles fit; a grid needing more cells than the cell store holds is refused.
    let mut small = CellList::<f64, 2, Fixed<16>, Fixed<4>>::default();
    let before = p.x().to_vec();
    assert!(matches!(
        small.rebuild(&mut p, &dom, 0.2),
        Err(Error::CapacityExceeded { capacity: 4, .. })
    ));
    assert_eq!(p.x(), &before[..]);
    let mut cells = CellList::<f64, 2, Fixed<16>, Fixed<64>>::default();
    cells.rebuild(&mut p, &dom, 0.3).unwrap();
    let mut pairs = PairList::<f64, 2, Fixed<17>, Fixed<8>>::default();
    assert!(matches!(
        pairs.rebuild(Par::Seq, &cells, p.x()),
        Err(Error::CapacityExceeded { capacity: 8, .. })
    ));
    assert_eq!(
        pairs.pairs(),
        0,
        "a refused first build leaves the list empty"
    );
    let mut pairs = PairList::<f64, 2, Fixed<17>, Fixed<256>>::default();
    pairs.rebuild(Par::Seq, &cells, p.x()).unwrap();
    assert!(pairs.pairs() >= 16);
}

/// Calls its second argument with every neighbour of particle i (the first).
type Query<'a> = &'a dyn Fn(usize, &mut dyn FnMut(usize));

/// A refused rebuild leaves the previous structure as it was, so that operators on the
/// previous particle set still run (before, they indexed out of bounds).
#[test]
fn a_refused_rebuild_keeps_the_previous_structure() {
    let dom = Domain::<f64, 2>::unit_periodic();
    let lattice = |n: usize| {
        let mut p = Particles::<f64, 2, Fixed<32>>::default();
        for k in 0..n {
            let x = nalgebra::Vector2::new((k % 4) as f64 * 0.25 + 0.1, (k / 4) as f64 * 0.125);
            p.push(x, SVector::zeros(), 1.0, 1.0, 0.0).unwrap();
        }
        p
    };
    let neighbours = |nb: Query<'_>, n: usize| {
        (0..n)
            .map(|i| {
                let mut v = Vec::new();
                nb(i, &mut |j| v.push(j));
                v.sort_unstable();
                v
            })
            .collect::<Vec<_>>()
    };
    // 16 particles on a 3 × 3 grid (radius 0.3); then 8 particles at radius 0.12 need more
    // cells than the 16 the store holds. Before the fix the particle columns had already
    // shrunk to 8 when the cell store refused, and the next query on the 16 panicked.
    let mut first = lattice(16);
    let mut cells = CellList::<f64, 2, Fixed<16>, Fixed<16>>::default();
    cells.rebuild(&mut first, &dom, 0.3).unwrap();
    let before = neighbours(
        &|i, f| cells.for_each(first.x(), i, |j, _, _| f(j)).unwrap(),
        16,
    );
    let mut fewer = lattice(8);
    assert!(matches!(
        cells.rebuild(&mut fewer, &dom, 0.12),
        Err(Error::CapacityExceeded { capacity: 16, .. })
    ));
    assert_eq!(cells.built_for(), 16);
    let after = neighbours(
        &|i, f| cells.for_each(first.x(), i, |j, _, _| f(j)).unwrap(),
        16,
    );
    assert_eq!(before, after);
    let mut small = lattice(16);
    let mut cells = CellList::<f64, 2, Fixed<16>, Fixed<64>>::default();
    cells.rebuild(&mut small, &dom, 0.3).unwrap();
    // The pair list: its pair columns (150) cannot hold the pairs at a larger radius.
    let mut pairs = PairList::<f64, 2, Fixed<17>, Fixed<150>>::default();
    pairs.rebuild(Par::Seq, &cells, small.x()).unwrap();
    let (count, listed) = (
        pairs.pairs(),
        neighbours(
            &|i, f| pairs.for_each(small.x(), i, |j, _, _| f(j)).unwrap(),
            16,
        ),
    );
    let mut wide = CellList::<f64, 2, Fixed<16>, Fixed<64>>::default();
    wide.rebuild(&mut small, &dom, 0.49).unwrap();
    assert!(matches!(
        pairs.rebuild(Par::Seq, &wide, small.x()),
        Err(Error::CapacityExceeded { capacity: 150, .. })
    ));
    assert_eq!(pairs.pairs(), count);
    assert_eq!(
        neighbours(
            &|i, f| pairs.for_each(small.x(), i, |j, _, _| f(j)).unwrap(),
            16
        ),
        listed
    );
}

#[test]
fn stale_structures_are_detected() {
    let dom = Domain::<f64, 1>::unit_periodic();
    let mut p = Particles::<f64, 1>::new();
    for k in 0..10 {
        p.push(
            SVector::from([k as f64 / 10.0]),
            SVector::zeros(),
            1.0,
            1.0,
            0.0,
        )
        .unwrap();
    }
    let mut cells = CellList::<f64, 1>::new();
    cells.rebuild(&mut p, &dom, 0.25).unwrap();
    let mut pairs = PairList::<f64, 1>::new();
    assert!(matches!(
        pairs.rebuild(Par::Seq, &cells, &p.x()[..5]),
        Err(Error::StaleNeighbours {
            built_for: 10,
            given: 5
        })
    ));
    // A direct query with a shorter x, or an index past the set, is refused and visits
    // nothing (it indexed out of bounds before).
    pairs.rebuild(Par::Seq, &cells, p.x()).unwrap();
    let mut visited = 0;
    let short = &p.x()[..3];
    assert_eq!(
        cells.for_each(short, 7, |_, _, _| visited += 1),
        Err(Error::StaleNeighbours {
            built_for: 10,
            given: 3
        })
    );
    assert_eq!(
        cells.for_each_near(short, &SVector::from([0.5]), |_, _, _| visited += 1),
        Err(Error::StaleNeighbours {
            built_for: 10,
            given: 3
        })
    );
    assert_eq!(
        pairs.for_each(short, 7, |_, _, _| visited += 1),
        Err(Error::StaleNeighbours {
            built_for: 10,
            given: 3
        })
    );
    for e in [
        cells.for_each(p.x(), 10, |_, _, _| visited += 1),
        pairs.for_each(p.x(), usize::MAX, |_, _, _| visited += 1),
    ] {
        assert!(matches!(e, Err(Error::IndexOutOfRange { len: 10, .. })));
    }
    assert_eq!(visited, 0);
    // A list that was never built has no neighbours anywhere, and says so without panicking.
    let empty = CellList::<f64, 1>::new();
    assert_eq!(
        empty.for_each_near(&[], &SVector::from([0.5]), |_, _, _| visited += 1),
        Ok(())
    );
    assert!(empty.for_each(&[], 0, |_, _, _| visited += 1).is_err());
    assert_eq!(visited, 0);
}

#[test]
fn cell_ranges_cover_the_particles_once_and_refuse_other_cells() {
    let dom = Domain::<f64, 2>::unit_periodic();
    let mut p = Particles::<f64, 2>::new();
    for k in 0..50 {
        let x = nalgebra::Vector2::new((k as f64 * 0.618).fract(), (k as f64 * 0.377).fract());
        p.push(x, SVector::zeros(), 1.0, 1.0, 0.0).unwrap();
    }
    let mut cells = CellList::<f64, 2>::new();
    assert_eq!(cells.cell_range(0), None, "nothing built yet");
    cells.rebuild(&mut p, &dom, 0.2).unwrap();
    let total: usize = cells.cells().iter().product();
    let mut next = 0;
    for c in 0..total {
        let r = cells.cell_range(c).unwrap();
        assert_eq!(r.start, next, "cell {c} does not follow the previous one");
        next = r.end;
    }
    assert_eq!(next, p.len());
    assert_eq!(cells.cell_range(total), None);
    assert_eq!(cells.cell_range(usize::MAX), None);
}

/// `for_each_within` makes exactly the calls of `for_each` whose |r_ij|·scale < end, in the
/// same order and with the same bits (the Verlet list computes a batch of separations and of
/// the radial factor at once; `0.0 == -0.0` would hide a sign, hence the bits), for every
/// particle, at a cut inside the radius and at one beyond it. The radial factor is a rational
/// function with a pole at r = 0 (evaluated there for i itself, as a gradient factor is, and
/// handed over as ∞), so that a lane mixed up with another shows.
fn check_within<const D: usize>(nb: &impl Neighbours<f64, D>, x: &[SVector<f64, D>]) {
    let g = |d: f64| (1.0 - d) / (d * (3.0 + d));
    let bits = |(j, r, d): (usize, SVector<f64, D>, f64)| {
        (j, r.map(f64::to_bits), d.to_bits(), g(d).to_bits())
    };
    for (scale, end) in [(2.5 / nb.radius(), 2.0), (1.0 / nb.radius(), 1.5)] {
        for i in 0..x.len() {
            let want: Vec<_> = visits(nb, x, i)
                .into_iter()
                .filter(|v| v.2 * scale < end)
                .map(bits)
                .collect();
            let mut got = Vec::new();
            nb.for_each_within(x, i, scale, end, g, |j, r, d, k| {
                got.push((j, r.map(f64::to_bits), d.to_bits(), k.to_bits()))
            })
            .unwrap();
            assert_eq!(got, want, "particle {i}, cut at {end}/{scale}");
        }
    }
}

/// Every (j, r_ij, |r_ij|) that `nb` visits for particle i, in its order.
fn visits<const D: usize>(
    nb: &impl Neighbours<f64, D>,
    x: &[SVector<f64, D>],
    i: usize,
) -> Vec<(usize, SVector<f64, D>, f64)> {
    let mut v = Vec::new();
    nb.for_each(x, i, |j, r, d| v.push((j, r, d))).unwrap();
    v
}

/// The Verlet list refuses what it cannot answer for: a particle moved farther than half its
/// skin (naming the first one), a source built for another set, a periodic axis shorter than
/// twice its radius, and more pairs than a fixed store holds; a refused rebuild leaves the list
/// as it was. Its one-pass (one thread) and two-pass (parallel blocks, fixed store) builds store
/// the same candidates.
#[test]
fn a_verlet_list_refuses_moves_beyond_its_skin_and_bad_sources() {
    let dom = Domain::<f64, 2>::unit_periodic();
    let mut p = Particles::<f64, 2>::new();
    for k in 0..100 {
        let x = nalgebra::Vector2::new((k % 10) as f64 + 0.5, (k / 10) as f64 + 0.5) / 10.0;
        p.push(x, SVector::zeros(), 1.0, 1.0, 0.0).unwrap();
    }
    let mut cells = CellList::<f64, 2>::new();
    cells.rebuild(&mut p, &dom, 0.22).unwrap();
    let mut verlet = VerletList::<f64, 2>::new();
    verlet.rebuild(Par::Seq, &cells, p.x(), &dom).unwrap();
    let built = verlet.pairs();
    // Support 0.2: half the skin is 0.01.
    let mut x = p.x().to_vec();
    x[37].x += 0.0099;
    verlet.check_positions(&x, 0.2).unwrap();
    x[61].y -= 0.0101;
    x[80].y -= 0.05;
    match verlet.check_positions(&x, 0.2) {
        Err(Error::MovedSinceRebuild { index: 61, allowed }) => {
            assert!((allowed - 0.01).abs() < 1e-12)
        }
        other => panic!("{other:?}"),
    }
    // A support beyond the radius, and a NaN position, are refused too.
    assert!(verlet.check_positions(p.x(), 0.23).is_err());
    let mut nan = p.x().to_vec();
    nan[5].x = f64::NAN;
    assert!(matches!(
        verlet.check_positions(&nan, 0.2),
        Err(Error::MovedSinceRebuild { index: 5, .. })
    ));
    // A source built for another set.
    assert!(matches!(
        verlet.rebuild(Par::Seq, &cells, &p.x()[..99], &dom),
        Err(Error::StaleNeighbours {
            built_for: 100,
            given: 99
        })
    ));
    // A domain whose periodic axis is too short for the radius (the nearest image would be
    // ambiguous).
    let short = Domain::new([0.0, 0.0], [0.4, 1.0], [true, true]).unwrap();
    assert!(matches!(
        verlet.rebuild(Par::Seq, &cells, p.x(), &short),
        Err(Error::PeriodicAxisTooShort { axis: 0, .. })
    ));
    assert_eq!(verlet.pairs(), built, "refusals leave the list as it was");
    verlet.check_positions(p.x(), 0.2).unwrap();
    // A fixed store: too small is refused before anything changes; large enough, the same
    // candidates as the one-pass build; parallel blocks too.
    let mut fixed = VerletList::<f64, 2, Fixed<101>, Fixed<2048>>::default();
    fixed.rebuild(Par::Seq, &cells, p.x(), &dom).unwrap();
    let mut tiny = VerletList::<f64, 2, Fixed<101>, Fixed<64>>::default();
    assert!(matches!(
        tiny.rebuild(Par::Seq, &cells, p.x(), &dom),
        Err(Error::CapacityExceeded { capacity: 64, .. })
    ));
    assert_eq!(tiny.pairs(), 0);
    #[cfg(feature = "rayon")]
    let mut par = VerletList::<f64, 2>::new();
    #[cfg(feature = "rayon")]
    par.rebuild(Par::Rayon { block: 7 }, &cells, p.x(), &dom)
        .unwrap();
    for i in 0..p.len() {
        let one = visits(&verlet, p.x(), i);
        assert_eq!(one, visits(&fixed, p.x(), i), "particle {i}");
        #[cfg(feature = "rayon")]
        assert_eq!(one, visits(&par, p.x(), i), "particle {i}, parallel build");
    }
    assert_eq!(fixed.pairs(), built);
}

/// What the model relies on: a gather over the Verlet list equals the same gather over the cell
/// list it was built from, bit for bit, after moves of up to half the skin (the pairs the Verlet
/// list no longer sees lie beyond the support, where the kernel is exactly zero).
#[test]
fn gathers_over_a_verlet_list_equal_those_over_its_cell_list_to_the_bit() {
    use sphi::ops::FluidOutputs;
    use sphi::{FitForm, Rational, Sph};
    let n = 24;
    let dx = 1.0 / n as f64;
    let dom = Domain::<f64, 2>::unit_periodic();
    let mut p = Particles::<f64, 2>::new();
    for k in 0..n * n {
        let (i, j) = ((k % n) as f64, (k / n) as f64);
        let jitter = nalgebra::Vector2::new((3.1 * k as f64).sin(), (1.3 * k as f64).cos());
        let x = nalgebra::Vector2::new(i + 0.5, j + 0.5) * dx + jitter * (0.25 * dx);
        let u = nalgebra::Vector2::new((6.0 * x.y).sin(), (5.0 * x.x).cos());
        p.push(x, u, dx * dx, 1.0 + 0.01 * x.x, 0.1 * x.y).unwrap();
    }
    let sph = Sph::<Rational<9>, 2, 1, f64>::new(3.0 * dx).unwrap();
    let support = sph.radius();
    let mut cells = CellList::<f64, 2>::new();
    cells.rebuild(&mut p, &dom, support * 1.1).unwrap();
    let mut verlet = VerletList::<f64, 2>::new();
    verlet.rebuild(Par::Seq, &cells, p.x(), &dom).unwrap();
    let allowed = verlet.allowed_move(support);
    let run = |p: &Particles<f64, 2>, par: Par, on_cells: bool| {
        let m = p.len();
        let (mut r, mut q, mut u) = (vec![0.0; m], vec![0.0; m], vec![SVector::zeros(); m]);
        let out = FluidOutputs {
            rho: &mut r,
            p: &mut q,
            u: &mut u,
        };
        let f = p.fields();
        if on_cells {
            sph.fit(par, &cells, FitForm::Direct, &f, out).unwrap();
        } else {
            sph.fit(par, &verlet, FitForm::Direct, &f, out).unwrap();
        }
        (r, q, u)
    };
    let at_rest = run(&p, Par::Seq, true);
    for (k, x) in p.columns_mut().x.iter_mut().enumerate() {
        let a = 0.7 * k as f64;
        *x += nalgebra::Vector2::new(a.cos(), a.sin()) * (0.99 * allowed);
    }
    let by_verlet = run(&p, Par::Seq, false);
    assert_eq!(run(&p, Par::Seq, true), by_verlet);
    #[cfg(feature = "rayon")]
    assert_eq!(run(&p, Par::rayon(), false), by_verlet);
    // The sums are not trivially equal: the moves changed them.
    assert_ne!(at_rest.0, by_verlet.0);
}

/// A cell list whose cells are exactly as wide as its radius cannot answer for that radius once
/// a particle leaves its cell, but can for a smaller support: `rebuild_within` then gives a
/// Verlet list at the support (what the model falls back to within a step), whose gather is the
/// cell list's to the bit; radii outside (0, the source's] are refused.
#[test]
fn a_verlet_list_within_a_smaller_radius_asks_less_of_its_source() {
    use sphi::{Sph, WendlandC4};
    let dom = Domain::<f64, 2>::unit_periodic();
    let mut p = Particles::<f64, 2>::new();
    for k in 0..24 * 24 {
        let x = nalgebra::Vector2::new((k % 24) as f64 + 0.5, (k / 24) as f64 + 0.5) / 24.0;
        p.push(x, SVector::zeros(), 1.0 / 576.0, 1.0 + 0.1 * x.y, 0.0)
            .unwrap();
    }
    let mut cells = CellList::<f64, 2>::new();
    cells.rebuild(&mut p, &dom, 0.125).unwrap(); // 8 cells of edge 0.125 per axis
    assert_eq!(cells.cells(), [8, 8]);
    let sph = Sph::<WendlandC4, 2, 0, f64>::new(0.03).unwrap(); // support 0.06
    // Every particle 0.022 along x: those 0.021 below a cell's edge leave it.
    for x in p.columns_mut().x.iter_mut() {
        x.x += 0.022;
    }
    let mut verlet = VerletList::<f64, 2>::new();
    assert!(matches!(
        verlet.rebuild(Par::Seq, &cells, p.x(), &dom),
        Err(Error::MovedSinceRebuild { .. })
    ));
    verlet
        .rebuild_within(Par::Seq, &cells, p.x(), &dom, sph.radius())
        .unwrap();
    assert_eq!(verlet.allowed_move(sph.radius()), 0.0);
    let density = |nb: &dyn Fn(&mut [f64])| {
        let mut out = vec![0.0; p.len()];
        nb(&mut out);
        out
    };
    let f = p.fields();
    let m = p.m().to_vec();
    let on_cells = density(&|o| {
        sph.fit_scalar(Par::Seq, &cells, sphi::FitForm::Direct, &f, &m, o)
            .unwrap()
    });
    let on_verlet = density(&|o| {
        sph.fit_scalar(Par::Seq, &verlet, sphi::FitForm::Direct, &f, &m, o)
            .unwrap()
    });
    assert_eq!(on_cells, on_verlet);
    for bad in [0.0, -1.0, 0.13, f64::NAN] {
        assert!(matches!(
            verlet.rebuild_within(Par::Seq, &cells, p.x(), &dom, bad),
            Err(Error::InvalidParameter { name: "radius", .. })
        ));
    }
}

/// The grid's fineness: refused outside 1..=MAX with nothing changed; every accepted value
/// finds the same pairs (the brute-force property above covers all of them), and the reach
/// covers the radius.
#[test]
fn cells_per_radius_outside_its_range_is_refused_and_changes_nothing() {
    let mut cells = CellList::<f64, 3>::new();
    assert_eq!(
        cells.cells_per_radius(),
        2,
        "two cells per radius in 3D by default"
    );
    assert_eq!(CellList::<f64, 2>::new().cells_per_radius(), 1);
    let max = CellList::<f64, 3>::MAX_CELLS_PER_RADIUS;
    for k in [0, max + 1, usize::MAX] {
        assert!(matches!(
            cells.set_cells_per_radius(k),
            Err(Error::InvalidParameter {
                name: "cells_per_radius",
                ..
            })
        ));
        assert_eq!(cells.cells_per_radius(), 2);
    }
    let dom = Domain::<f64, 3>::unit_periodic();
    // 8³ particles: enough that the grid is not capped at a few cells per particle.
    let mut p = Particles::<f64, 3>::new();
    for k in 0..512 {
        let x =
            SVector::<f64, 3>::from([k % 8, (k / 8) % 8, k / 64].map(|i| (i as f64 + 0.5) / 8.0));
        p.push(x, SVector::zeros(), 1.0, 1.0, 0.0).unwrap();
    }
    for k in 1..=max {
        cells.set_cells_per_radius(k).unwrap();
        cells.rebuild(&mut p, &dom, 0.27).unwrap();
        // floor(k / 0.27) cells per axis (3, 7, 11), and the least reach whose cells span the
        // radius: k itself here.
        let n = (k as f64 / 0.27).floor();
        assert_eq!(cells.cells(), [n as usize; 3]);
        assert_eq!(cells.reach(), [k; 3]);
        assert!(k as f64 / n >= 0.27 && (k - 1) as f64 / n < 0.27);
    }
}
