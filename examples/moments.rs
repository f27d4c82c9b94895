//! Prints one filter's moment tables as CSV.
//!
//! ```text
//! cargo run --release --example moments -- --filter wendland-c4 --dim 2 --order 2
//! ```
//!
//! Columns: k, J_k, c_k = Θ_k J_k, M_k, M̃_k, L_k = M_k/Θ_k and L_adf, the k-th moment
//! ∫₀^R q^{2k+ν−1} φ_n dq of the order-n approximate deconvolution filter (equal to L_k for
//! k ≤ n, (5.40)). Every table is a compile-time constant of `sphi`; this program only picks
//! the monomorphisation that matches the command line.

use sphi::{Filter, Moments};
use std::process::ExitCode;

/// Every filter of the catalogue, by name.
macro_rules! catalogue {
    ($($name:literal => $f:ty: [$($n:literal)*];)*) => {
        const FILTERS: &[&str] = &[$($name),*];

        fn by_name(filter: &str, dim: usize, n: usize) -> Result<(), String> {
            match filter {
                $($name => by_dim::<$f>(dim, n),)*
                other => Err(format!("unknown filter '{other}': choose {}", FILTERS.join(", "))),
            }
        }
    };
}

sphi::filters!(catalogue);

struct Args {
    filter: String,
    dim: usize,
    order: usize,
}

fn parse() -> Result<Args, String> {
    let mut filter = None;
    let mut dim = None;
    let mut order = None;
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match flag.as_str() {
            "--filter" => filter = Some(value("--filter")?),
            "--dim" => dim = Some(sphi_support::args::dimension(&value("--dim")?)?),
            "--order" => {
                let v = value("--order")?;
                order = Some(v.parse().map_err(|_| {
                    format!("order '{v}' is not a non-negative integer: choose 0 up to the filter's maximum")
                })?);
            }
            "-h" | "--help" => {
                return Err(format!(
                    "usage: moments --filter <name> --dim <1|2|3> --order <n>; filters: {}",
                    FILTERS.join(", ")
                ));
            }
            _ => {
                return Err(format!(
                    "unknown argument '{flag}': use --filter <name>, --dim <1|2|3>, --order <n>"
                ));
            }
        }
    }
    Ok(Args {
        filter: filter.unwrap_or_else(|| "wendland-c4".into()),
        dim: dim.unwrap_or(2),
        order: order.unwrap_or(2),
    })
}

/// Prints the table of `F` in `D` dimensions for order `n`.
fn table<F: Filter, const D: usize>(n: usize) -> Result<(), String> {
    if n > F::MAX_ORDER {
        return Err(format!(
            "order {n} is not admissible for {} (Δ^{n} w is not a function): choose 0..={}",
            F::NAME,
            F::MAX_ORDER
        ));
    }
    let adf = Moments::<F, D>::adf_moments(n);
    println!("k,J,c,M,Mt,L,L_adf");
    for (k, l_adf) in adf.iter().enumerate().take(8) {
        println!(
            "{k},{:.16e},{:.16e},{:.16e},{:.16e},{:.16e},{:.16e}",
            Moments::<F, D>::J[k],
            Moments::<F, D>::C[k],
            Moments::<F, D>::M[k],
            Moments::<F, D>::SQUARE[k],
            Moments::<F, D>::L[k],
            l_adf
        );
    }
    Ok(())
}

fn by_dim<F: Filter>(dim: usize, n: usize) -> Result<(), String> {
    match dim {
        1 => table::<F, 1>(n),
        2 => table::<F, 2>(n),
        _ => table::<F, 3>(n),
    }
}

fn run(args: &Args) -> Result<(), String> {
    by_name(&args.filter, args.dim, args.order)
}

fn main() -> ExitCode {
    match parse().and_then(|a| run(&a)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("moments: {e}");
            ExitCode::FAILURE
        }
    }
}
