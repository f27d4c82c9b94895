//! Every rank ends a failed call with the same [`Failure`]: the ranks that failed offer theirs,
//! the one naming the lowest global particle (then the lowest rank) is broadcast, and each
//! rank rebuilds it, typed where the error's fields are numbers, as text otherwise.

use crate::Failure;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use sphi::{Error, Quantity};

/// Every quantity an error can name, by the index that crosses the wire.
const QUANTITIES: [Quantity; 16] = [
    Quantity::Position,
    Quantity::Velocity,
    Quantity::Mass,
    Quantity::Density,
    Quantity::Pressure,
    Quantity::FilteredDensity,
    Quantity::FilteredPressure,
    Quantity::FilteredVelocity,
    Quantity::Volume,
    Quantity::Coefficient,
    Quantity::Output,
    Quantity::SmoothingLength,
    Quantity::Momentum,
    Quantity::KineticEnergy,
    Quantity::InternalEnergy,
    Quantity::TimeStep,
];

/// What crosses the wire for an error: kind, then its numbers.
const WORDS: usize = 6;

fn quantity(q: Quantity) -> f64 {
    QUANTITIES
        .iter()
        .position(|&k| k == q)
        .map_or(-1.0, |k| k as f64)
}

/// The particle a failure names, if any (the order of the agreement).
fn particle(f: &Failure) -> Option<usize> {
    match f {
        Failure::Model {
            error:
                Error::Unstable { index, .. }
                | Error::NonFinite { index, .. }
                | Error::NonPositive { index, .. }
                | Error::MovedSinceRebuild { index, .. },
            ..
        } => Some(*index),
        _ => None,
    }
}

/// The numbers of a model error that can be rebuilt on another rank (kind 0: only the text).
fn words(e: &Error) -> [f64; WORDS] {
    match *e {
        Error::Unstable {
            step,
            time,
            index,
            quantity: q,
            value,
        } => [1.0, step as f64, time, index as f64, quantity(q), value],
        Error::NonFinite { quantity: q, index } => [2.0, 0.0, 0.0, index as f64, quantity(q), 0.0],
        Error::NonPositive {
            quantity: q,
            index,
            value,
        } => [3.0, 0.0, 0.0, index as f64, quantity(q), value],
        Error::PeerFailed { rank } => [4.0, rank as f64, 0.0, 0.0, 0.0, 0.0],
        Error::MovedSinceRebuild { index, allowed } => [5.0, 0.0, 0.0, index as f64, 0.0, allowed],
        _ => [0.0; WORDS],
    }
}

fn rebuild(w: &[f64; WORDS]) -> Option<Error> {
    let q = || QUANTITIES.get(usize::try_from(w[4] as i64).ok()?).copied();
    Some(match w[0] as i64 {
        1 => Error::Unstable {
            step: w[1] as usize,
            time: w[2],
            index: w[3] as usize,
            quantity: q()?,
            value: w[5],
        },
        2 => Error::NonFinite {
            quantity: q()?,
            index: w[3] as usize,
        },
        3 => Error::NonPositive {
            quantity: q()?,
            index: w[3] as usize,
            value: w[5],
        },
        4 => Error::PeerFailed {
            rank: w[1] as usize,
        },
        5 => Error::MovedSinceRebuild {
            index: w[3] as usize,
            allowed: w[5],
        },
        _ => return None,
    })
}

/// Called by every rank once a collective has told them that some rank failed; `mine` is
/// this rank's own failure, if it had one.
pub(crate) fn agree(world: &SimpleCommunicator, mine: Option<Failure>) -> Failure {
    let order = match &mine {
        Some(f) => particle(f).map_or(u64::MAX - 1, |i| i as u64),
        None => u64::MAX,
    };
    let mut all = vec![0u64; world.size() as usize];
    world.all_gather_into(&order, &mut all[..]);
    let winner = (0..all.len()).min_by_key(|&r| (all[r], r)).unwrap_or(0);
    let me = world.rank() as usize;
    let root = world.process_at_rank(winner as i32);
    // Its numbers, then its text (length first).
    let (mut numbers, text) = match (&mine, me == winner) {
        (Some(f), true) => {
            let w = match f {
                Failure::Model { error, .. } => words(error),
                _ => [0.0; WORDS],
            };
            (w, f.to_string().into_bytes())
        }
        _ => ([0.0; WORDS], Vec::new()),
    };
    root.broadcast_into(&mut numbers[..]);
    let mut len = text.len() as u64;
    root.broadcast_into(&mut len);
    let mut text = if me == winner {
        text
    } else {
        vec![0u8; len as usize]
    };
    root.broadcast_into(&mut text[..]);
    if let (true, Some(f)) = (me == winner, mine) {
        return f;
    }
    match rebuild(&numbers) {
        Some(error) => Failure::Model {
            rank: winner,
            error,
        },
        None => Failure::Remote {
            rank: winner,
            message: String::from_utf8_lossy(&text).into_owned(),
        },
    }
}
