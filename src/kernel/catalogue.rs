//! The filter catalogue: every filter with a command-line name, its type and its admissible
//! orders, written once.
//!
//! Programs that turn a name read at run time into a monomorphised kernel (the drivers, the
//! table generators, the benchmarks, the tests) expand [`filters!`](crate::filters) instead of
//! typing the list again; a new filter is one file in `kernel/filter/` plus one line here. The
//! test suite checks every entry against [`Filter::NAME`](crate::Filter::NAME) and
//! [`Filter::MAX_ORDER`](crate::Filter::MAX_ORDER).

/// Expands a callback macro over the filter catalogue.
///
/// `filters!(cb)` invokes `cb! { name => Type: [orders]; ... }` once, with one entry per filter:
/// the Gaussian, Wendland C2/C4/C6, the cubic and quintic B-splines, the polynomial filter (5.44)
/// and the rational filter for every exponent 1 ≤ p ≤ 16. `filters!(cb: "wendland-c6", "rational-9")` passes only the named
/// entries, in that order (a name that is not in the catalogue does not compile). The orders are
/// every admissible one, 0 ..= [`Filter::MAX_ORDER`](crate::Filter::MAX_ORDER).
/// `filters!(cb(args...))` and `filters!(cb(args...): names...)` put `args...` before the
/// entries, for a callback that takes its own leading arguments.
///
/// ```
/// use sphi::Filter;
/// macro_rules! names {
///     ($($name:literal => $f:ty: [$($n:literal)*];)*) => {
///         [$((<$f as Filter>::NAME, <$f as Filter>::MAX_ORDER, [$($n),*].len())),*]
///     };
/// }
/// let list = sphi::filters!(names: "wendland-c4", "rational-7");
/// assert_eq!(list, [("wendland-c4", 2, 3), ("rational-7", 3, 4)]);
/// ```
#[macro_export]
macro_rules! filters {
    ($cb:ident $(($($args:tt)*))?) => {
        $crate::filters! {$cb $(($($args)*))?:
            "gaussian", "wendland-c2", "wendland-c4", "wendland-c6", "cubic-spline",
            "quintic-spline", "polynomial-7", "rational-1", "rational-2", "rational-3", "rational-4", "rational-5",
            "rational-6", "rational-7", "rational-8", "rational-9", "rational-10", "rational-11",
            "rational-12", "rational-13", "rational-14", "rational-15", "rational-16"}
    };
    ($cb:ident $(($($args:tt)*))?: $($name:tt),+ $(,)?) => {
        $crate::__filter_entries! {$cb ($($($args)*)?) [] $($name)+}
    };
}

/// The entries of [`filters!`]: collects the named ones, then calls the callback once.
#[doc(hidden)]
#[macro_export]
macro_rules! __filter_entries {
    ($cb:ident $args:tt [$($acc:tt)*]) => { $crate::__filter_call! {$cb $args $($acc)*} };
    ($cb:ident $args:tt [$($acc:tt)*] "gaussian" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "gaussian" => $crate::Gaussian: [0 1 2 3 4 5 6 7 8];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "wendland-c2" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "wendland-c2" => $crate::WendlandC2: [0 1];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "wendland-c4" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "wendland-c4" => $crate::WendlandC4: [0 1 2];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "wendland-c6" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "wendland-c6" => $crate::WendlandC6: [0 1 2 3];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "cubic-spline" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "cubic-spline" => $crate::CubicSpline: [0 1];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "quintic-spline" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "quintic-spline" => $crate::QuinticSpline: [0 1 2];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "polynomial-7" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "polynomial-7" => $crate::Polynomial7: [0 1];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-1" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "rational-1" => $crate::Rational<1>: [0];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-2" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "rational-2" => $crate::Rational<2>: [0 1];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-3" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "rational-3" => $crate::Rational<3>: [0 1];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-4" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "rational-4" => $crate::Rational<4>: [0 1 2];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-5" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)* "rational-5" => $crate::Rational<5>: [0 1 2];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-6" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-6" => $crate::Rational<6>: [0 1 2 3];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-7" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-7" => $crate::Rational<7>: [0 1 2 3];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-8" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-8" => $crate::Rational<8>: [0 1 2 3 4];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-9" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-9" => $crate::Rational<9>: [0 1 2 3 4];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-10" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-10" => $crate::Rational<10>: [0 1 2 3 4 5];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-11" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-11" => $crate::Rational<11>: [0 1 2 3 4 5];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-12" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-12" => $crate::Rational<12>: [0 1 2 3 4 5 6];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-13" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-13" => $crate::Rational<13>: [0 1 2 3 4 5 6];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-14" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-14" => $crate::Rational<14>: [0 1 2 3 4 5 6 7];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-15" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-15" => $crate::Rational<15>: [0 1 2 3 4 5 6 7];] $($rest)*}
    };
    ($cb:ident $args:tt [$($acc:tt)*] "rational-16" $($rest:tt)*) => {
        $crate::__filter_entries! {$cb $args [$($acc)*
            "rational-16" => $crate::Rational<16>: [0 1 2 3 4 5 6 7 8];] $($rest)*}
    };
}

/// Calls the callback of [`filters!`] with its leading arguments and the entries.
#[doc(hidden)]
#[macro_export]
macro_rules! __filter_call {
    ($cb:ident ($($args:tt)*) $($entries:tt)*) => { $cb! { $($args)* $($entries)* } };
}
