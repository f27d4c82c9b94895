//! The paper's spectral analysis of one filter: c_dissip and c_instab per order (5.45)–(5.46)
//! as CSV, and with `--plots <dir>` the paper's Figures 6, 7 and 8 as PNG with the CSV of their
//! curves.
//!
//! ```text
//! cargo run --release --example spectra -- --filter wendland-c6 --dim 2
//! cargo run --release --example spectra -- --filter wendland-c6 --dim 2 --plots docs/spectra
//! ```
//!
//! Figure 6: the two coefficients against n. Figure 7: φ̂_n(κ) for every admissible n. Figure 8:
//! the resolution of identity φ̂_n(κ)ŵ(κ). κ = |k|h on 0 ≤ κ ≤ 8 (the coefficients integrate
//! to κ_c = π).

use sphi::Filter;
use sphi::spectrum::{KAPPA_CUTOFF, Spectrum};
use sphi_support::files::Csv;
use sphi_support::plot::{self, Axis, Figure, Series, Style};
use std::path::PathBuf;
use std::process::ExitCode;

struct Args {
    filter: String,
    dim: usize,
    plots: Option<PathBuf>,
}

fn parse() -> Result<Args, String> {
    let (mut filter, mut dim, mut plots) = (None, None, None);
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match flag.as_str() {
            "--filter" => filter = Some(value("--filter")?),
            "--dim" => dim = Some(sphi_support::args::dimension(&value("--dim")?)?),
            "--plots" => plots = Some(PathBuf::from(value("--plots")?)),
            _ => {
                return Err(format!(
                    "unknown argument '{flag}': use --filter <name>, --dim <1|2|3>, --plots <dir>"
                ));
            }
        }
    }
    Ok(Args {
        filter: filter.unwrap_or_else(|| "wendland-c6".into()),
        dim: dim.unwrap_or(2),
        plots,
    })
}

macro_rules! catalogue {
    ($($name:literal => $f:ty: [$($n:literal)*];)*) => {
        const FILTERS: &[&str] = &[$($name),*];

        fn by_name(a: &Args) -> Result<(), String> {
            match a.filter.as_str() {
                $($name => match a.dim {
                    1 => run::<$f, 1>(a),
                    2 => run::<$f, 2>(a),
                    _ => run::<$f, 3>(a),
                },)*
                other => Err(format!("unknown filter '{other}': choose {}", FILTERS.join(", "))),
            }
        }
    };
}

sphi::filters!(catalogue);

fn io(e: impl std::fmt::Display) -> String {
    e.to_string()
}

fn run<F: Filter, const D: usize>(a: &Args) -> Result<(), String> {
    let orders: Vec<usize> = (0..=F::MAX_ORDER).collect();
    let coefficients: Vec<(usize, f64, f64)> = orders
        .iter()
        .map(|&n| {
            (
                n,
                Spectrum::<F, D>::c_dissip(n),
                Spectrum::<F, D>::c_instab(n),
            )
        })
        .collect();
    println!("n,c_dissip,c_instab");
    for (n, d, i) in &coefficients {
        println!("{n},{d:.9e},{i:.9e}");
    }
    let Some(dir) = &a.plots else {
        return Ok(());
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    let tag = format!("{}-{}d", F::NAME, D);
    let file = |stem: &str, ext: &str| dir.join(format!("{stem}-{tag}.{ext}"));
    // Figure 6.
    let dis: Vec<(f64, f64)> = coefficients.iter().map(|c| (c.0 as f64, c.1)).collect();
    let ins: Vec<(f64, f64)> = coefficients.iter().map(|c| (c.0 as f64, c.2)).collect();
    let ticks: Vec<f64> = orders.iter().map(|&n| n as f64).collect();
    plot::lines(
        &file("figure6", "png"),
        &Figure {
            title: format!(
                "{}, ν = {D}: numerical dissipation and instability (5.45)–(5.46)",
                F::NAME
            ),
            x: Axis::linear("deconvolution order n").ticks(&ticks),
            y: Axis::linear("coefficient"),
            series: vec![
                Series {
                    label: "c_dissip".into(),
                    points: &dis,
                    style: Style::nth(0),
                },
                Series {
                    label: "c_instab".into(),
                    points: &ins,
                    style: Style::nth(1),
                },
            ],
        },
    )
    .map_err(io)?;
    // Figures 7 and 8: the curves, also as CSV.
    let kappas: Vec<f64> = (0..=400).map(|i| i as f64 * 0.02).collect();
    let mut header = vec!["kappa".to_string(), "w_hat".to_string()];
    for n in &orders {
        header.push(format!("phi_hat_{n}"));
        header.push(format!("identity_{n}"));
    }
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let rows: Vec<Vec<f64>> = kappas
        .iter()
        .map(|&k| {
            let mut r = vec![k, Spectrum::<F, D>::w_hat(k)];
            for &n in &orders {
                r.push(Spectrum::<F, D>::phi_hat(n, k));
                r.push(Spectrum::<F, D>::identity(n, k));
            }
            r
        })
        .collect();
    Csv::write(&file("curves", "csv"), &header_refs, &rows).map_err(io)?;
    for (fig, column, what) in [
        ("figure7", 2, "φ̂_n(κ), the deconvolution filters' transfer"),
        ("figure8", 3, "φ̂_n(κ)ŵ(κ), the resolution of identity"),
    ] {
        let curves: Vec<Vec<(f64, f64)>> = orders
            .iter()
            .map(|&n| rows.iter().map(|r| (r[0], r[column + 2 * n])).collect())
            .collect();
        let series = curves
            .iter()
            .zip(&orders)
            .map(|(c, n)| Series {
                label: format!("n = {n}"),
                points: c,
                style: Style::nth(*n).plain(),
            })
            .collect();
        plot::lines(
            &file(fig, "png"),
            &Figure {
                title: format!("{}, ν = {D}: {what} (κ_c = {KAPPA_CUTOFF:.3})", F::NAME),
                x: Axis::linear("κ = |k| h"),
                y: Axis::linear(if column == 2 { "φ̂_n" } else { "φ̂_n ŵ" }),
                series,
            },
        )
        .map_err(io)?;
    }
    eprintln!(
        "spectra: wrote the figures and curves of {tag} in {}",
        dir.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    match parse().and_then(|a| by_name(&a)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("spectra: {e}");
            ExitCode::FAILURE
        }
    }
}
