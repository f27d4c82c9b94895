//! Typed errors: every rejected input says what was wrong and where.

use core::fmt;

/// A per-particle (or per-call) quantity named in an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Quantity {
    /// Particle position.
    Position,
    /// Particle velocity.
    Velocity,
    /// Particle mass.
    Mass,
    /// De-filtered density ρ.
    Density,
    /// De-filtered pressure p.
    Pressure,
    /// Filtered density ⟨ρ⟩.
    FilteredDensity,
    /// Filtered pressure ⟨p⟩.
    FilteredPressure,
    /// Filtered velocity ũ.
    FilteredVelocity,
    /// Volume element V.
    Volume,
    /// A coefficient field (κ, stress, ...).
    Coefficient,
    /// An operator's output buffer (or a value an operator wrote into it).
    Output,
    /// The smoothing length h.
    SmoothingLength,
    /// The momentum Σ m u of a diagnostic sum.
    Momentum,
    /// The kinetic energy Σ ½ m |u|² of a diagnostic sum.
    KineticEnergy,
    /// The internal energy Σ m e(ρ) of a diagnostic sum.
    InternalEnergy,
    /// A time step.
    TimeStep,
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Mass => "mass",
            Quantity::Density => "density",
            Quantity::Pressure => "pressure",
            Quantity::FilteredDensity => "filtered density",
            Quantity::FilteredPressure => "filtered pressure",
            Quantity::FilteredVelocity => "filtered velocity",
            Quantity::Volume => "volume",
            Quantity::Coefficient => "coefficient",
            Quantity::Output => "operator output",
            Quantity::SmoothingLength => "smoothing length",
            Quantity::Momentum => "momentum sum",
            Quantity::KineticEnergy => "kinetic-energy sum",
            Quantity::InternalEnergy => "internal-energy sum",
            Quantity::TimeStep => "time step",
        })
    }
}

/// Fixed-capacity storage that ran out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Storage {
    /// Particle columns.
    Particles,
    /// Cells of a cell list.
    Cells,
    /// Cached neighbour pairs.
    Pairs,
}

impl fmt::Display for Storage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Storage::Particles => "particle",
            Storage::Cells => "cell",
            Storage::Pairs => "pair",
        })
    }
}

/// What a checked constructor or operator rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// The smoothing length must be finite and strictly positive.
    InvalidSmoothingLength {
        /// The rejected value, widened to `f64`.
        h: f64,
    },
    /// The smoothing length is valid but h^{−(ν+2)} overflows or underflows the scalar type.
    SmoothingLengthOutOfRange {
        /// The rejected value, widened to `f64`.
        h: f64,
        /// Spatial dimension ν.
        dim: usize,
    },
    /// A particle quantity is NaN or infinite.
    NonFinite {
        /// Which quantity.
        quantity: Quantity,
        /// Particle index.
        index: usize,
    },
    /// A particle quantity that must be positive is not.
    NonPositive {
        /// Which quantity.
        quantity: Quantity,
        /// Particle index.
        index: usize,
        /// The value, widened to `f64`.
        value: f64,
    },
    /// A particle lies outside a non-periodic axis of the domain.
    OutsideDomain {
        /// Particle index.
        index: usize,
        /// Axis.
        axis: usize,
        /// The coordinate, widened to `f64`.
        coordinate: f64,
    },
    /// The domain's bounds on an axis are not finite with `lo < hi` and a finite length.
    InvalidDomain {
        /// Axis.
        axis: usize,
    },
    /// A periodic axis is shorter than twice the support radius (images would interact twice).
    PeriodicAxisTooShort {
        /// Axis.
        axis: usize,
        /// Axis length, as `f64`.
        length: f64,
        /// Support radius, as `f64`.
        radius: f64,
    },
    /// Fixed-capacity storage is too small.
    CapacityExceeded {
        /// Which storage.
        storage: Storage,
        /// Its capacity.
        capacity: usize,
        /// What was required.
        required: usize,
    },
    /// A layout's size computed from a parameter overflows, or exceeds the most particles a
    /// neighbour structure indexes ([`MAX_PARTICLES`](crate::particles::MAX_PARTICLES)).
    TooManyParticles {
        /// The parameter that sets the size.
        name: &'static str,
        /// Its value, as `f64`.
        value: f64,
        /// The largest size allowed.
        limit: usize,
    },
    /// A field's length differs from the number of particles.
    LengthMismatch {
        /// Which field.
        quantity: Quantity,
        /// The number of particles.
        expected: usize,
        /// The field's length.
        found: usize,
    },
    /// A model or scene parameter is out of its valid range.
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The rejected value, widened to `f64`.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A time step produced a non-finite value or a density outside the sane band.
    Unstable {
        /// Step number (starting at 0).
        step: usize,
        /// Simulated time at the start of the failing step.
        time: f64,
        /// Particle index (in the current, cell-sorted order).
        index: usize,
        /// Which quantity.
        quantity: Quantity,
        /// Its value.
        value: f64,
    },
    /// A neighbour structure's search radius is smaller than the kernel's support radius (it
    /// would drop pairs).
    NeighbourRadiusTooSmall {
        /// The structure's search radius, as `f64`.
        radius: f64,
        /// The support radius the operator needs, as `f64`.
        support: f64,
    },
    /// A particle index is not one of the set's particles (a direct call of
    /// [`Neighbours::for_each`](crate::Neighbours::for_each) with `index >= len`).
    IndexOutOfRange {
        /// The index passed.
        index: usize,
        /// The number of particles.
        len: usize,
    },
    /// A particle moved after the neighbour structure was built farther than the structure
    /// allows (see [`Neighbours::check_positions`](crate::Neighbours::check_positions)): its
    /// sums would miss pairs.
    MovedSinceRebuild {
        /// The first particle found (in the structure's order).
        index: usize,
        /// How far it may move, in the positions' units: beyond its cell for a cell list, from
        /// its position at the rebuild for a Verlet list, 0 for a pair list.
        allowed: f64,
    },
    /// A particle's neighbours do not determine its moment correction (see
    /// [`Sph::corrections`](crate::Sph::corrections)): fewer than the basis has monomials, or
    /// all of them on a lower-dimensional set.
    SingularMoments {
        /// The particle.
        index: usize,
    },
    /// A scene diagnostic came out infinite or NaN for a finite state (see
    /// [`Scene::diagnostics`](crate::scene::Scene::diagnostics)).
    NonFiniteDiagnostic {
        /// The diagnostic's column name.
        column: &'static str,
        /// Its value.
        value: f64,
    },
    /// The wall particles beyond one side of the fluid box disagree on the wall's velocity or
    /// slip, so the mirror remeshing ([`AtWalls::Mirror`](crate::model::AtWalls::Mirror))
    /// has no one image there.
    MixedWall {
        /// Axis of the side.
        axis: usize,
        /// 0 for the low side, 1 for the high one.
        side: usize,
        /// The first wall particle that disagrees with an earlier one.
        index: usize,
    },
    /// A neighbour structure was built for a different particle set.
    StaleNeighbours {
        /// Particles the structure was built for.
        built_for: usize,
        /// Particles passed now.
        given: usize,
    },
    /// Another rank of a domain decomposition failed during the step, which this rank left at
    /// the next halo exchange ([`Halo`](crate::model::Halo)).
    PeerFailed {
        /// The lowest rank that failed.
        rank: usize,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidSmoothingLength { h } => {
                write!(
                    f,
                    "smoothing length h = {} is not finite and positive",
                    Num(h)
                )
            }
            Error::SmoothingLengthOutOfRange { h, dim } => write!(
                f,
                "smoothing length h = {} is out of range: h^-{} is not a normal number of the scalar type",
                Num(h),
                dim + 2
            ),
            Error::NonFinite { quantity, index } => {
                write!(f, "particle {index}: {quantity} is not finite")
            }
            Error::NonPositive {
                quantity,
                index,
                value,
            } => write!(
                f,
                "particle {index}: {quantity} = {} is not positive",
                Num(value)
            ),
            Error::OutsideDomain {
                index,
                axis,
                coordinate,
            } => write!(
                f,
                "particle {index}: coordinate {} on non-periodic axis {axis} is outside the domain",
                Num(coordinate)
            ),
            Error::InvalidDomain { axis } => {
                write!(
                    f,
                    "domain axis {axis}: bounds must be finite with lo < hi and a finite length hi - lo"
                )
            }
            Error::PeriodicAxisTooShort {
                axis,
                length,
                radius,
            } => write!(
                f,
                "periodic axis {axis} has length {}, less than twice the support radius {}",
                Num(length),
                Num(radius)
            ),
            Error::CapacityExceeded {
                storage,
                capacity,
                required,
            } => write!(
                f,
                "{storage} storage full: capacity {capacity}, {required} required"
            ),
            Error::TooManyParticles { name, value, limit } => write!(
                f,
                "parameter {name} = {} asks for more than {limit} particles (or cells)",
                Num(value)
            ),
            Error::LengthMismatch {
                quantity,
                expected,
                found,
            } => write!(f, "{quantity} has {found} entries for {expected} particles"),
            Error::InvalidParameter {
                name,
                value,
                requirement,
            } => write!(
                f,
                "parameter {name} = {} is invalid: it must be {requirement}",
                Num(value)
            ),
            Error::Unstable {
                step,
                time,
                index,
                quantity,
                value,
            } => write!(
                f,
                "unstable at step {step} (t = {}): particle {index} has {quantity} = {}",
                Num(time),
                Num(value)
            ),
            Error::NeighbourRadiusTooSmall { radius, support } => write!(
                f,
                "neighbour search radius {} is smaller than the kernel support radius {}: rebuild the neighbour structure with a larger radius",
                Num(radius),
                Num(support)
            ),
            Error::IndexOutOfRange { index, len } => write!(
                f,
                "particle index {index} is out of range for a set of {len} particles"
            ),
            Error::MovedSinceRebuild { index, allowed } => write!(
                f,
                "particle {index} moved farther than {} since the neighbour structure was built: rebuild it",
                Num(allowed)
            ),
            Error::SingularMoments { index } => write!(
                f,
                "particle {index}: its neighbours do not determine the moment correction (too few, or on a lower-dimensional set)"
            ),
            Error::NonFiniteDiagnostic { column, value } => write!(
                f,
                "diagnostic {column} = {} is not finite: the state is beyond the range of the scene's formulas",
                Num(value)
            ),
            Error::MixedWall { axis, side, index } => write!(
                f,
                "wall particle {index}: its velocity or slip differs from another wall's beyond the {} side of axis {axis}, so the remeshing has no one mirror there",
                if side == 0 { "low" } else { "high" }
            ),
            Error::StaleNeighbours { built_for, given } => write!(
                f,
                "neighbour structure built for {built_for} particles, called with {given}: rebuild it"
            ),
            Error::PeerFailed { rank } => {
                write!(f, "rank {rank} failed during the step: this rank left it")
            }
        }
    }
}

/// A number in a message: plain where that is short, in scientific notation where the plain
/// form would run to hundreds of digits (`1e300`, `5e-324`).
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-4..1e7).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl core::error::Error for Error {}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    #[test]
    fn messages_print_extreme_numbers_in_scientific_notation() {
        let e = Error::InvalidSmoothingLength { h: 1e300 };
        assert_eq!(
            e.to_string(),
            "smoothing length h = 1e300 is not finite and positive"
        );
        let e = Error::NonPositive {
            quantity: Quantity::Mass,
            index: 3,
            value: -5e-324,
        };
        assert_eq!(e.to_string(), "particle 3: mass = -5e-324 is not positive");
        // Ordinary numbers stay plain, non-finite ones readable.
        let e = Error::InvalidParameter {
            name: "cfl",
            value: 1.5,
            requirement: "in (0, 1]",
        };
        assert_eq!(
            e.to_string(),
            "parameter cfl = 1.5 is invalid: it must be in (0, 1]"
        );
        assert_eq!(Num(f64::NEG_INFINITY).to_string(), "-inf");
        assert_eq!(Num(0.0).to_string(), "0");
        // No message of any variant is longer than a line, whatever the numbers.
        for v in [f64::MAX, f64::MIN_POSITIVE, 1e-310, -1e200, f64::NAN] {
            let e = Error::Unstable {
                step: usize::MAX,
                time: v,
                index: usize::MAX,
                quantity: Quantity::Density,
                value: v,
            };
            assert!(e.to_string().len() < 160, "{e}");
        }
    }
}
