//! Moving numbers between ranks: the halo exchange of a step's columns (with the neighbouring
//! ranks only), the all-to-all that migrates particles, and the status round that ends a failed
//! step on every rank.

use mpi::collective::SystemOperation;
use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use sphi::Error;
use sphi::model::Halo;
use sphi::model::halo::Column;

/// Status of a round: no rank failed.
const OK: u64 = u64::MAX;

/// The lowest rank that reports `failed` (every rank calls this at the same point), `None` if
/// none does.
pub(crate) fn lowest_failed(world: &SimpleCommunicator, failed: bool) -> Option<usize> {
    let mine = if failed { world.rank() as u64 } else { OK };
    let mut low = OK;
    world.all_reduce_into(&mine, &mut low, SystemOperation::min());
    (low != OK).then_some(low as usize)
}

/// Sends `send[q]` to rank q and returns what every rank sent here, by sender.
pub(crate) fn all_to_all(world: &SimpleCommunicator, send: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let counts: Vec<i32> = send.iter().map(|s| s.len() as i32).collect();
    let mut rcounts = vec![0i32; send.len()];
    world.all_to_all_into(&counts[..], &mut rcounts[..]);
    let displs = offsets(&counts);
    let rdispls = offsets(&rcounts);
    let flat: Vec<f64> = send.concat();
    let total: usize = rcounts.iter().map(|&c| c as usize).sum();
    let mut rflat = vec![0.0; total];
    {
        let sb = Partition::new(&flat[..], &counts[..], &displs[..]);
        let mut rb = PartitionMut::new(&mut rflat[..], &rcounts[..], &rdispls[..]);
        world.all_to_all_varcount_into(&sb, &mut rb);
    }
    rdispls
        .iter()
        .zip(&rcounts)
        .map(|(&d, &c)| rflat[d as usize..(d + c) as usize].to_vec())
        .collect()
}

/// Sends `send[q]` to every rank q it is not empty for and receives `lengths[q]` numbers from
/// every rank q that is not zero for: the ranks whose slabs touch this one's, nothing with the
/// others (an all-to-all would cost every rank K − 1 messages per round).
pub(crate) fn with_neighbours(
    world: &SimpleCommunicator,
    send: &[Vec<f64>],
    lengths: &[usize],
) -> Vec<Vec<f64>> {
    let mut got: Vec<Vec<f64>> = lengths.iter().map(|&n| vec![0.0; n]).collect();
    let messages = got.iter().filter(|g| !g.is_empty()).count()
        + send.iter().filter(|s| !s.is_empty()).count();
    mpi::request::multiple_scope(messages, |scope, requests| {
        for (q, buf) in got.iter_mut().enumerate().filter(|(_, b)| !b.is_empty()) {
            let from = world.process_at_rank(q as i32);
            requests.add(from.immediate_receive_into(scope, &mut buf[..]));
        }
        for (q, buf) in send.iter().enumerate().filter(|(_, b)| !b.is_empty()) {
            let to = world.process_at_rank(q as i32);
            requests.add(to.immediate_send(scope, &buf[..]));
        }
        let mut statuses = Vec::with_capacity(messages);
        requests.wait_all(&mut statuses);
    });
    got
}

/// Exclusive prefix sums.
pub(crate) fn offsets(counts: &[i32]) -> Vec<i32> {
    counts
        .iter()
        .scan(0, |s, &c| {
            let d = *s;
            *s += c;
            Some(d)
        })
        .collect()
}

/// The halo of one step on one rank: which local particles are copies, which of its own each
/// other rank holds copies of, and whether a peer's failure ended the step.
pub struct MpiHalo<'w> {
    world: &'w SimpleCommunicator,
    ghost: Vec<bool>,
    /// Per rank: the local indices of own particles it holds copies of, in local order.
    send: Vec<Vec<usize>>,
    /// Per rank: the local indices of the copies of its particles, in local order (the
    /// owner's order restricted: both sides sort by the same cell keys from the same order).
    recv: Vec<Vec<usize>>,
    /// The lowest rank that failed, once an exchange has seen it.
    pub(crate) aborted: Option<usize>,
    /// Exchanges (rounds) so far, and the numbers sent in them.
    pub(crate) rounds: usize,
    pub(crate) sent: usize,
    /// Wall time in them.
    pub(crate) seconds: f64,
}

impl<'w> MpiHalo<'w> {
    pub(crate) fn new(
        world: &'w SimpleCommunicator,
        ghost: Vec<bool>,
        send: Vec<Vec<usize>>,
        recv: Vec<Vec<usize>>,
    ) -> Self {
        MpiHalo {
            world,
            ghost,
            send,
            recv,
            aborted: None,
            rounds: 0,
            sent: 0,
            seconds: 0.0,
        }
    }

    /// Copies held here of other ranks' particles.
    pub fn ghosts(&self) -> usize {
        self.recv.iter().map(Vec::len).sum()
    }
}

impl<const D: usize> Halo<f64, D> for MpiHalo<'_> {
    fn distributed(&self) -> bool {
        true
    }
    fn is_ghost(&self, i: usize) -> bool {
        self.ghost[i]
    }
    fn exchange(&mut self, columns: &mut [Column<'_, f64, D>]) -> Result<(), Error> {
        exchange(self, columns)
    }
}

/// One round: every rank learns whether a peer failed (then all leave the step), else each
/// owner's values overwrite its copies, column by column in the order given, in messages
/// between neighbouring ranks.
fn exchange<const D: usize>(
    halo: &mut MpiHalo<'_>,
    columns: &mut [Column<'_, f64, D>],
) -> Result<(), Error> {
    let start = std::time::Instant::now();
    let done = round(halo, columns);
    halo.seconds += start.elapsed().as_secs_f64();
    done
}

fn round<const D: usize>(
    halo: &mut MpiHalo<'_>,
    columns: &mut [Column<'_, f64, D>],
) -> Result<(), Error> {
    if let Some(rank) = lowest_failed(halo.world, false) {
        halo.aborted = Some(rank);
        return Err(Error::PeerFailed { rank });
    }
    let width: usize = columns.iter().map(Column::width).sum();
    let send: Vec<Vec<f64>> = halo
        .send
        .iter()
        .map(|list| {
            let mut buf = Vec::with_capacity(list.len() * width);
            for &i in list {
                for c in columns.iter() {
                    buf.extend((0..c.width()).map(|k| c.get(i, k)));
                }
            }
            buf
        })
        .collect();
    halo.rounds += 1;
    halo.sent += send.iter().map(Vec::len).sum::<usize>();
    let lengths: Vec<usize> = halo.recv.iter().map(|l| l.len() * width).collect();
    let got = with_neighbours(halo.world, &send, &lengths);
    for (list, buf) in halo.recv.iter().zip(&got) {
        if buf.len() != list.len() * width {
            // The owner's list of this rank's copies disagrees with this rank's own.
            return Err(Error::LengthMismatch {
                quantity: sphi::Quantity::Output,
                expected: list.len() * width,
                found: buf.len(),
            });
        }
        let mut v = buf.iter();
        for &i in list {
            for c in columns.iter_mut() {
                for k in 0..c.width() {
                    c.set(i, k, v.next().copied().unwrap_or(f64::NAN));
                }
            }
        }
    }
    Ok(())
}
