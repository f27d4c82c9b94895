//! Turns criterion's saved estimates into the markdown tables of the README.
//!
//! ```text
//! cargo bench --bench filters
//! cargo run --release --example bench_table -- filters
//! ```
//!
//! and likewise `operators` and `steps`.
//!
//! Reads `target/criterion/**/benchmark.json` and the matching `new/estimates.json` (median
//! time per iteration) for every benchmark whose group starts with the given prefix, and prints
//! nanoseconds per element plus, for the `filters` benchmarks, the cost of φ_n relative to w
//! (φ₀) measured in the same run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The raw text after `"key":` (a string without quotes, or a number).
fn field<'a>(json: &'a str, key: &str) -> Option<&'a str> {
    let start = json.find(&format!("\"{key}\":"))? + key.len() + 3;
    let rest = json[start..].trim_start();
    if let Some(s) = rest.strip_prefix('"') {
        s.split('"').next()
    } else {
        rest.split([',', '}']).next().map(str::trim)
    }
}

struct Entry {
    group: String,
    function: String,
    value: String,
    ns_per_element: f64,
}

fn collect(dir: &Path, prefix: &str, out: &mut Vec<Entry>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n == "base" || n == "change") {
                continue;
            }
            collect(&p, prefix, out);
        } else if p.file_name().is_some_and(|n| n == "benchmark.json")
            && p.parent().is_some_and(|d| d.ends_with("new"))
        {
            let (Ok(meta), Ok(est)) = (
                std::fs::read_to_string(&p),
                std::fs::read_to_string(p.with_file_name("estimates.json")),
            ) else {
                continue;
            };
            let group = field(&meta, "group_id").unwrap_or("").to_string();
            if !group.starts_with(prefix) {
                continue;
            }
            let elements: f64 = field(&meta, "Elements")
                .and_then(|s| s.parse().ok())
                .unwrap_or(1.0);
            let median = est
                .find("\"median\":")
                .and_then(|i| field(&est[i..], "point_estimate"))
                .and_then(|s| s.parse::<f64>().ok());
            if let Some(m) = median {
                out.push(Entry {
                    group,
                    function: field(&meta, "function_id").unwrap_or("").to_string(),
                    value: field(&meta, "value_str")
                        .filter(|v| *v != "null")
                        .unwrap_or("")
                        .to_string(),
                    ns_per_element: m / elements,
                });
            }
        }
    }
}

fn filters_table(entries: &[Entry]) {
    // (filter, type) -> n -> (phi, dphi); plus the expanded-Horner baseline of w
    let mut rows: BTreeMap<(String, String), BTreeMap<usize, (f64, f64)>> = BTreeMap::new();
    let mut expanded: BTreeMap<(String, String), f64> = BTreeMap::new();
    for e in entries {
        let mut parts = e.group.split('/').skip(1);
        let (Some(filter), Some(ty), Ok(n)) = (parts.next(), parts.next(), e.value.parse()) else {
            continue;
        };
        let cell = rows
            .entry((filter.to_string(), ty.to_string()))
            .or_default()
            .entry(n)
            .or_insert((f64::NAN, f64::NAN));
        match e.function.as_str() {
            "phi" => cell.0 = e.ns_per_element,
            "dphi" => cell.1 = e.ns_per_element,
            "w-expanded" => {
                expanded.insert((filter.to_string(), ty.to_string()), e.ns_per_element);
            }
            _ => {}
        }
    }
    println!(
        "| filter | type | n | φ_n ns | dφ_n/dq ns | φ_n / w | dφ_n / dw | φ_n / w expanded |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (key, orders) in &rows {
        let (filter, ty) = key;
        let Some(&(w, dw)) = orders.get(&0) else {
            continue;
        };
        for (n, (p, dp)) in orders {
            let vs_expanded = expanded
                .get(key)
                .map_or("".to_string(), |e| format!("{:.2}", p / e));
            println!(
                "| {filter} | {ty} | {n} | {p:.2} | {dp:.2} | {:.2} | {:.2} | {vs_expanded} |",
                p / w,
                dp / dw
            );
        }
    }
}

/// Median ns per element of (group, function, value), if measured.
fn get(entries: &[Entry], group: &str, function: &str, value: &str) -> Option<f64> {
    entries
        .iter()
        .find(|e| e.group == group && e.function == function && e.value == value)
        .map(|e| e.ns_per_element)
}

fn operators_table(entries: &[Entry]) {
    let mut keys: Vec<(String, String)> = entries
        .iter()
        .filter_map(|e| {
            let mut p = e.group.split('/').skip(1);
            Some((p.next()?.to_string(), p.next()?.to_string()))
        })
        .collect();
    keys.sort();
    keys.dedup();
    let mpairs = |ns: Option<f64>| ns.map_or("—".into(), |ns| format!("{:.0}", 1e3 / ns));
    let speedup = |seq: Option<f64>, par: Option<f64>| match (seq, par) {
        (Some(s), Some(p)) => format!("{:.2}×", s / p),
        _ => "—".into(),
    };
    println!("Neighbour search (ns per particle):\n");
    println!(
        "| ν | filter | cell list rebuild | pair list, 1 thread | pair list, rayon speedup | Verlet list, 1 thread | Verlet list, rayon speedup |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (d, f) in &keys {
        let g = format!("operators/{d}/{f}/rebuild");
        let at = |id: &str, par: &str| get(entries, &g, id, par);
        let cells = at("cells", "");
        if cells.is_none() {
            continue;
        }
        let ns = |v: Option<f64>| v.map_or("—".into(), |v| format!("{v:.0}"));
        println!(
            "| {d} | {f} | {} | {} | {} | {} | {} |",
            ns(cells),
            ns(at("pairs", "seq")),
            speedup(at("pairs", "seq"), at("pairs", "par")),
            ns(at("verlet", "seq")),
            speedup(at("verlet", "seq"), at("verlet", "par")),
        );
    }
    println!(
        "\nFiltering gathers (million pair evaluations per second on one core), over the cell list and over its Verlet list:\n"
    );
    println!(
        "| ν | filter | density Σ m_j w_ij | rayon speedup | FIT (ρ, p, u) | rayon speedup | density, Verlet | FIT, Verlet | FIT: Verlet / cells |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (d, f) in &keys {
        let g = format!("operators/{d}/{f}/fit");
        let at = |id: &str, par: &str| get(entries, &g, id, par);
        let (ds, fs, fv) = (
            at("density", "seq"),
            at("fit", "seq"),
            at("fit-verlet", "seq"),
        );
        if ds.is_none() {
            continue;
        }
        println!(
            "| {d} | {f} | {} | {} | {} | {} | {} | {} | {} |",
            mpairs(ds),
            speedup(ds, at("density", "par")),
            mpairs(fs),
            speedup(fs, at("fit", "par")),
            mpairs(at("density-verlet", "seq")),
            mpairs(fv),
            speedup(fs, fv),
        );
    }
    println!("\nDe-filtered operators (million pair evaluations per second on one core):\n");
    println!(
        "| ν | filter | n | D(u) | G(p) | D(σ) | L | all four fused | fused: rayon speedup | fused: cost / cost at n = 0 |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (d, f) in &keys {
        for n in 0..=8 {
            let g = format!("operators/{d}/{f}/n{n}");
            let fs = get(entries, &g, "fused", "seq");
            if fs.is_none() {
                continue;
            }
            let base = get(entries, &format!("operators/{d}/{f}/n0"), "fused", "seq");
            let ratio = match (fs, base) {
                (Some(a), Some(b)) => format!("{:.2}", a / b),
                _ => "—".into(),
            };
            println!(
                "| {d} | {f} | {n} | {} | {} | {} | {} | {} | {} | {ratio} |",
                mpairs(get(entries, &g, "divergence", "")),
                mpairs(get(entries, &g, "gradient", "")),
                mpairs(get(entries, &g, "stress", "")),
                mpairs(get(entries, &g, "laplacian", "")),
                mpairs(fs),
                speedup(fs, get(entries, &g, "fused", "par")),
            );
        }
    }
}

fn steps_table(entries: &[Entry]) {
    let rate = |ns: Option<f64>| ns.map_or("—".into(), |ns| format!("{:.2}", 1e3 / ns));
    let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => format!("{:.2}", a / b),
        _ => "—".into(),
    };
    println!("One full time step (million particle-steps per second):\n");
    println!("| scene | particles | n | 1 thread | rayon | rayon speedup | cost / cost at n = 0 |");
    println!("|---|---|---|---|---|---|---|");
    for size in ["1e4", "1e5"] {
        for scene in ["taylor-green", "poiseuille", "cavity"] {
            let g = format!("steps/{scene}/{size}");
            for n in ["n0", "n3"] {
                let (s, p) = (get(entries, &g, n, "seq"), get(entries, &g, n, "par"));
                if s.is_none() {
                    continue;
                }
                println!(
                    "| {scene} | {size} | {} | {} | {} | {}× | {} |",
                    &n[1..],
                    rate(s),
                    rate(p),
                    ratio(s, p),
                    ratio(s, get(entries, &g, "n0", "seq"))
                );
            }
        }
    }
    println!("\nWhat a physical term costs (Taylor–Green, n = 1, one thread):\n");
    println!("| particles | terms | ns per particle-step | cost / inviscid | rayon speedup |");
    println!("|---|---|---|---|---|");
    for size in ["1e4", "1e5"] {
        let g = format!("steps/tg-terms/{size}");
        let base = get(entries, &g, "inviscid", "seq");
        for t in [
            "inviscid",
            "laplacian",
            "stress",
            "laplacian+body",
            "laplacian+shifting",
            "laplacian+diffusion",
        ] {
            let (s, p) = (get(entries, &g, t, "seq"), get(entries, &g, t, "par"));
            let Some(ns) = s else { continue };
            println!(
                "| {size} | {t} | {ns:.0} | {} | {}× |",
                ratio(s, base),
                ratio(s, p)
            );
        }
    }
}

fn main() -> ExitCode {
    let prefix = std::env::args().nth(1).unwrap_or_else(|| "filters".into());
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    let mut entries = Vec::new();
    collect(&target.join("criterion"), &prefix, &mut entries);
    if entries.is_empty() {
        eprintln!(
            "bench_table: no criterion results for '{prefix}' under {}: run `cargo bench --bench {prefix}` first",
            target.display()
        );
        return ExitCode::FAILURE;
    }
    if prefix == "filters" {
        filters_table(&entries);
    } else if prefix == "operators" {
        operators_table(&entries);
    } else if prefix == "steps" {
        steps_table(&entries);
    } else {
        entries.sort_by(|a, b| {
            (&a.group, &a.function, &a.value).cmp(&(&b.group, &b.function, &b.value))
        });
        println!("| group | benchmark | parameter | ns/element |");
        println!("|---|---|---|---|");
        for e in &entries {
            println!(
                "| {} | {} | {} | {:.2} |",
                e.group, e.function, e.value, e.ns_per_element
            );
        }
    }
    ExitCode::SUCCESS
}
