//! The page in a real browser: headless Chromium loads it from a server on the loopback
//! address, runs both panes of the Taylor–Green vortex to a fixed time, and the numbers it
//! prints must be the native driver's for the same configuration; a screenshot must show the
//! particles; a bad parameter typed into the form must show the library's message.
//!
//! Needs `bash web/build.sh` first (the module in `www/`), Chromium (`SPHI_CHROMIUM`, default
//! `chromium`; Debian's package) and the native driver (`SPHI_SPH2D`, default the main
//! workspace's `target/release/examples/sph2d`). `.ci/run` provides all three.

use base64::Engine;
use serde_json::{Value, json};
use sphi_web::sim::{Config, FilterKind, Pane, SceneKind};
use std::io::{Read, Write};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const RESOLUTION: usize = 16;
const T_END: f64 = 0.05;

fn here() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn content_type(name: &str) -> &'static str {
    match name.rsplit('.').next() {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        _ => "application/octet-stream",
    }
}

/// A static server for `www/` on 127.0.0.1 (a thread per request); its port.
fn serve() -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            std::thread::spawn(move || {
                let mut stream = stream;
                let mut buf = [0u8; 8192];
                let n = stream.read(&mut buf).unwrap_or(0);
                let request = String::from_utf8_lossy(&buf[..n]);
                let path = request.split_whitespace().nth(1).unwrap_or("/");
                let path = path.split('?').next().unwrap_or("/");
                let name = match path.trim_start_matches('/') {
                    "" => "index.html",
                    other => other,
                };
                // Plain file names of www/ only.
                let file = (!name.contains('/') && !name.contains(".."))
                    .then(|| std::fs::read(here().join("www").join(name)).ok())
                    .flatten();
                let (status, body, kind) = match file {
                    Some(b) => ("200 OK", b, content_type(name)),
                    None => ("404 Not Found", b"not found".to_vec(), "text/plain"),
                };
                let head = format!(
                    "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                    body.len()
                );
                let _ = stream.write_all(head.as_bytes());
                let _ = stream.write_all(&body);
            });
        }
    });
    port
}

/// Runs `program` with `args` to its end within `limit`; its stdout.
fn run(program: &Path, args: &[String], limit: Duration) -> String {
    let mut child = Command::new(program)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", program.display()));
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut out = String::new();
        stdout.read_to_string(&mut out).unwrap();
        out
    });
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(
                status.success(),
                "{} {args:?} failed: {status}",
                program.display()
            );
            return reader.join().unwrap();
        }
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("{} did not finish within {limit:?}", program.display());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A WebDriver session of headless Chromium through `chromedriver` (W3C protocol over plain
/// HTTP on the loopback address): real time, real clicks and keystrokes.
struct Browser {
    driver: std::process::Child,
    port: u16,
    session: String,
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// One HTTP/1.1 request to 127.0.0.1:`port`; the status and the body.
fn http(port: u16, method: &str, path: &str, body: Option<&Value>) -> (u16, String) {
    try_http(port, method, path, body).unwrap_or_else(|e| panic!("{method} {path}: {e}"))
}

/// [`http`], the connection's errors returned (a server that listens but is not ready yet
/// resets it).
fn try_http(
    port: u16,
    method: &str,
    path: &str,
    body: Option<&Value>,
) -> std::io::Result<(u16, String)> {
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port))?;
    stream.set_read_timeout(Some(Duration::from_secs(90)))?;
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let request = format!(
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    stream.write_all(request.as_bytes())?;
    // Read the head, then exactly the body it announces (the server may keep the connection).
    let mut raw = Vec::new();
    let mut byte = [0u8; 4096];
    let split = loop {
        if let Some(k) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            break k;
        }
        let n = stream.read(&mut byte)?;
        if n == 0 {
            return Err(std::io::Error::other("connection closed in the head"));
        }
        raw.extend_from_slice(&byte[..n]);
    };
    let head = String::from_utf8_lossy(&raw[..split]).to_ascii_lowercase();
    let mut body = raw[split + 4..].to_vec();
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let length = head.lines().find_map(|l| {
        l.strip_prefix("content-length:")
            .and_then(|v| v.trim().parse::<usize>().ok())
    });
    let chunked = head.contains("transfer-encoding: chunked");
    let complete = |b: &[u8]| match length {
        Some(n) => b.len() >= n,
        None if chunked => b.windows(5).any(|w| w == b"0\r\n\r\n"),
        None => false,
    };
    while !complete(&body) {
        let n = stream.read(&mut byte)?;
        if n == 0 {
            break;
        }
        body.extend_from_slice(&byte[..n]);
    }
    let text = String::from_utf8_lossy(&body).into_owned();
    if !chunked {
        return Ok((status, text));
    }
    let (mut out, mut rest) = (String::new(), text.as_str());
    while let Some((size, tail)) = rest.split_once("\r\n") {
        let n = usize::from_str_radix(size.trim(), 16).unwrap_or(0);
        if n == 0 {
            break;
        }
        out.push_str(&tail[..n]);
        rest = tail[n..].trim_start_matches("\r\n");
    }
    Ok((status, out))
}

impl Browser {
    fn start() -> Browser {
        let port = free_port();
        let program =
            std::env::var_os("SPHI_CHROMEDRIVER").unwrap_or_else(|| "chromedriver".into());
        let driver = Command::new(&program)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {program:?} (Debian's chromium-driver): {e}"));
        // Listening is not ready: a session requested too early can be reset (seen in CI), so
        // wait for the W3C status to say ready.
        let start = Instant::now();
        let ready = || match try_http(port, "GET", "/status", None) {
            Ok((200, text)) => serde_json::from_str::<Value>(&text)
                .is_ok_and(|v| v["value"]["ready"] == Value::Bool(true)),
            _ => false,
        };
        while !ready() {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "chromedriver did not become ready"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let binary = std::env::var("SPHI_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
        let profile =
            std::env::temp_dir().join(format!("sphi-web-chromium-{}", std::process::id()));
        let args = [
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
            "--window-size=1400,1100",
        ]
        .iter()
        .map(|a| a.to_string())
        .chain([format!("--user-data-dir={}", profile.display())])
        .collect::<Vec<_>>();
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": binary, "args": args}
        }}});
        let mut browser = Browser {
            driver,
            port,
            session: String::new(),
        };
        let v = browser.call("POST", "/session", Some(&caps));
        browser.session = v["sessionId"].as_str().expect("a session").to_string();
        browser
    }

    /// A WebDriver command; its `value`.
    fn call(&self, method: &str, path: &str, body: Option<&Value>) -> Value {
        let (status, text) = http(self.port, method, path, body);
        let v: Value = serde_json::from_str(&text)
            .unwrap_or_else(|e| panic!("{method} {path}: {e} in {text:?}"));
        assert_eq!(status, 200, "{method} {path}: {v}");
        v["value"].clone()
    }

    fn at(&self, path: &str) -> String {
        format!("/session/{}{path}", self.session)
    }

    fn open(&self, url: &str) {
        self.call("POST", &self.at("/url"), Some(&json!({ "url": url })));
    }

    /// `script`'s value in the page.
    fn eval(&self, script: &str) -> Value {
        self.call(
            "POST",
            &self.at("/execute/sync"),
            Some(&json!({ "script": script, "args": [] })),
        )
    }

    /// The text of the element with id `id`, once it is not empty (within a minute).
    fn text_of(&self, id: &str) -> String {
        let start = Instant::now();
        loop {
            let v = self.eval(&format!(
                "return document.getElementById('{id}').textContent"
            ));
            let t = v.as_str().unwrap_or_default().to_string();
            if !t.is_empty() {
                return t;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "#{id} stayed empty"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn element(&self, css: &str) -> String {
        let v = self.call(
            "POST",
            &self.at("/element"),
            Some(&json!({"using": "css selector", "value": css})),
        );
        v.as_object()
            .and_then(|o| o.values().next())
            .and_then(Value::as_str)
            .expect("an element")
            .to_string()
    }

    /// Clears the input `css` and types `text` into it, as a user does.
    fn type_into(&self, css: &str, text: &str) {
        let e = self.element(css);
        self.call(
            "POST",
            &self.at(&format!("/element/{e}/clear")),
            Some(&json!({})),
        );
        self.call(
            "POST",
            &self.at(&format!("/element/{e}/value")),
            Some(&json!({ "text": text })),
        );
    }

    fn click(&self, css: &str) {
        let e = self.element(css);
        self.call(
            "POST",
            &self.at(&format!("/element/{e}/click")),
            Some(&json!({})),
        );
    }

    /// A PNG screenshot of the window.
    fn screenshot(&self) -> Vec<u8> {
        let v = self.call("GET", &self.at("/screenshot"), None);
        base64::engine::general_purpose::STANDARD
            .decode(v.as_str().expect("base64"))
            .unwrap()
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if !self.session.is_empty() {
            let _ = http(
                self.port,
                "DELETE",
                &format!("/session/{}", self.session),
                None,
            );
        }
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

/// The native driver's kinetic energy at the last output, its steps and its summary line, for
/// the test's Taylor–Green configuration.
fn driver(baseline: bool) -> (f64, usize, String) {
    driver_at(baseline, RESOLUTION, T_END, &[])
}

/// The same at resolution `n` to `t_end`, with `extra` options.
fn driver_at(baseline: bool, n: usize, t_end: f64, extra: &[&str]) -> (f64, usize, String) {
    let mut args = vec!["taylor-green".to_string()];
    args.extend(["--resolution".into(), n.to_string()]);
    args.extend(["--t-end".into(), t_end.to_string()]);
    args.extend(extra.iter().map(|a| a.to_string()));
    if baseline {
        args.push("--baseline".into());
    }
    driver_run(&args)
}

/// `sph2d <args> --quiet --outputs 1`: the kinetic energy at its end, its steps and its line.
fn driver_run(args: &[String]) -> (f64, usize, String) {
    let program = std::env::var_os("SPHI_SPH2D")
        .map(PathBuf::from)
        .unwrap_or_else(|| here().join("../target/release/examples/sph2d"));
    assert!(
        program.exists(),
        "{} does not exist: build the driver (cargo build --release --example sph2d)",
        program.display()
    );
    // A directory per call: the tests run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = std::env::temp_dir().join(format!("sphi-web-driver-{}-{call}", std::process::id()));
    let mut args = args.to_vec();
    args.extend(["--quiet", "--outputs", "1", "--out"].map(String::from));
    args.push(out.display().to_string());
    let line = run(&program, &args, Duration::from_secs(60));
    let csv = std::fs::read_to_string(out.join("diagnostics.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
    let col = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
    let _ = std::fs::remove_dir_all(&out);
    (
        col("kinetic_energy").parse().unwrap(),
        col("step").parse::<f64>().unwrap() as usize,
        line.trim().to_string(),
    )
}

fn config(baseline: bool) -> Config {
    Config {
        scene: SceneKind::TaylorGreen,
        filter: if baseline {
            FilterKind::WendlandC6
        } else {
            FilterKind::Rational9
        },
        order: usize::from(!baseline),
        baseline,
        resolution: RESOLUTION,
        t_end: T_END,
        outputs: 1,
    }
}

/// Within 1e-12 relative: the page's f64 arithmetic is the driver's, but its `sin`, `cos` and
/// `exp` (the vortex's initial fields and exact solution) are Rust's own on wasm32 and the C
/// library's natively, which may differ in the last bit.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs()
}

#[test]
fn the_panes_step_as_the_native_driver_does() {
    let dam = |baseline: bool| Config {
        scene: SceneKind::DamBreak,
        filter: FilterKind::WendlandC6,
        order: usize::from(!baseline),
        resolution: 10,
        ..config(baseline)
    };
    let dam_args = |baseline: bool| {
        let mut a: Vec<String> = ["dam-break", "--resolution", "10", "--t-end"]
            .map(String::from)
            .to_vec();
        a.push(T_END.to_string());
        // The driver's dam break is textbook SPH unless an order is given (then Wendland C6).
        let mode: &[&str] = if baseline {
            &["--baseline", "--order", "0"]
        } else {
            &["--order", "1", "--filter", "wendland-c6"]
        };
        a.extend(mode.iter().map(|m| m.to_string()));
        a
    };
    for baseline in [false, true] {
        for (cfg, (ke, steps, line)) in [
            (config(baseline), driver(baseline)),
            (dam(baseline), driver_run(&dam_args(baseline))),
        ] {
            let mut pane = Pane::new(cfg).unwrap();
            while !pane.done() {
                pane.advance(100).unwrap();
            }
            let own = pane.kinetic_energy().unwrap();
            assert_eq!(pane.steps(), steps, "{cfg:?}");
            // Natively the same code on the same maths: the same number.
            assert_eq!(own.to_bits(), ke.to_bits(), "{cfg:?}: {own} against {ke}");
            let summary = pane.summary().unwrap();
            assert!(line.contains(&summary), "{summary:?} not in {line:?}");
        }
    }
}

/// The `key=value` field of a `pane <name> …` line of the page's #result.
fn field<'a>(result: &'a str, pane: &str, key: &str) -> &'a str {
    let line = result
        .lines()
        .find(|l| l.starts_with(&format!("pane {pane} ")))
        .unwrap_or_else(|| panic!("no line for pane {pane} in the page's result:\n{result}"));
    let start = line
        .find(&format!(" {key}="))
        .unwrap_or_else(|| panic!("no {key} in {line}"))
        + key.len()
        + 2;
    let rest = &line[start..];
    if key == "summary" {
        return rest.split(" stopped=").next().unwrap();
    }
    rest.split_whitespace().next().unwrap()
}

#[test]
fn the_page_in_a_browser_prints_the_drivers_numbers_draws_and_shows_refusals() {
    let wasm = here().join("www/sphi_web.wasm");
    assert!(
        wasm.exists(),
        "{} missing: run web/build.sh",
        wasm.display()
    );
    let port = serve();
    let page = format!("http://127.0.0.1:{port}/index.html");
    let browser = Browser::start();
    browser.open(&format!(
        "{page}?scene=taylor-green&filter=rational-9&order=1&resolution={RESOLUTION}&t_end={T_END}&outputs=1&run=test"
    ));
    let result = browser.text_of("result");
    for (name, baseline) in [("sphi", false), ("textbook", true)] {
        let (ke, steps, line) = driver(baseline);
        let own: f64 = field(&result, name, "kinetic_energy").parse().unwrap();
        assert!(
            close(own, ke),
            "{name}: the page's {own} against the driver's {ke}"
        );
        assert_eq!(field(&result, name, "steps"), steps.to_string(), "{name}");
        let summary = field(&result, name, "summary");
        assert!(
            !summary.is_empty() && line.contains(summary),
            "{summary:?} not in {line:?}"
        );
        let rate: f64 = field(&result, name, "rate").parse().unwrap();
        assert!(rate.is_finite() && rate > 0.0, "{name}: rate {rate}");
        eprintln!("{name}: {rate:.3e} particle-steps/s in headless Chromium; the driver: {line}");
    }

    // The canvases are drawn: the particles' colour ramp, not the white page.
    let shot = browser.screenshot();
    if let Some(path) = std::env::var_os("SPHI_WEB_SCREENSHOT") {
        std::fs::write(path, &shot).unwrap();
    }
    let mut reader = png::Decoder::new(std::io::Cursor::new(shot))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let mut coloured = 0usize;
    let mut distinct = std::collections::BTreeSet::new();
    for px in buf[..info.buffer_size()].chunks(channels) {
        let (r, g, b) = (px[0] as i32, px[1] as i32, px[2] as i32);
        if r.max(g).max(b) - r.min(g).min(b) > 40 {
            coloured += 1;
            distinct.insert((r / 8, g / 8, b / 8));
        }
    }
    // Two 420 × 420 canvases covered by 256 particles each: most of their 350,000 pixels.
    assert!(coloured > 100_000, "{coloured} coloured pixels");
    assert!(distinct.len() > 30, "{} distinct colours", distinct.len());

    // Bad parameters typed into the form: the library's message on the page, no crash; then a
    // good one runs again.
    browser.open(&page);
    browser.text_of("stats-sphi");
    for (input, value, message) in [
        (
            "#resolution",
            "0",
            "parameter resolution = 0 is invalid: it must be at least 4 particles per unit length",
        ),
        (
            "#order",
            "7",
            "parameter order = 7 is invalid: it must be admissible for rational-9: 0..=4",
        ),
    ] {
        browser.type_into("#resolution", "16");
        browser.type_into("#order", "1");
        browser.type_into(input, value);
        browser.click("#reset");
        let shown = browser.text_of("error");
        assert_eq!(shown, format!("SPH-i: {message}"));
    }
    browser.type_into("#order", "2");
    browser.click("#reset");
    let fine = browser.eval("return document.getElementById('error').textContent");
    assert_eq!(fine, json!(""));
    assert!(browser.text_of("stats-sphi").contains("256 particles"));
}

/// The rates the README reports: the page in headless Chromium against the native driver on
/// one thread, Taylor–Green at N = 32 to t = 0.2 (`cargo test --release -p sphi-web --
/// --ignored --nocapture`).
#[test]
#[ignore]
fn rates_in_the_browser_and_natively() {
    let (n, t_end) = (32, 0.2);
    let port = serve();
    let browser = Browser::start();
    browser.open(&format!(
        "http://127.0.0.1:{port}/index.html?scene=taylor-green&order=1&resolution={n}&t_end={t_end}&outputs=1&run=test"
    ));
    let result = browser.text_of("result");
    for (name, baseline) in [("sphi", false), ("textbook", true)] {
        let (ke, _, line) = driver_at(baseline, n, t_end, &["--serial"]);
        let own: f64 = field(&result, name, "kinetic_energy").parse().unwrap();
        // The last-bit differences of the initial fields grow with the steps where the
        // particles are not remeshed (textbook SPH): measured, not bounded at 1e-12 here.
        let rel = (own - ke).abs() / ke;
        assert!(rel < 1e-9, "{name}: {own} against {ke}");
        let rate: f64 = field(&result, name, "rate").parse().unwrap();
        let native = line.rsplit(", ").next().unwrap_or_default();
        eprintln!(
            "{name}: browser {rate:.3e} particle-steps/s, native one thread {native}; kinetic energy {own} against {ke} ({rel:.1e} relative)"
        );
    }
}
