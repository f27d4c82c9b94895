//! The page's interface: plain `extern "C"` functions over numbers and pointers into the
//! module's memory, so that the page needs no generated bindings. Panes are numbered handles;
//! a call that fails returns −1 (or NaN) and leaves the library's error message in the text
//! buffer ([`sphi_text`], [`sphi_text_len`]).

use crate::sim::{Config, FilterKind, Pane, SceneKind};
use std::cell::RefCell;

#[derive(Default)]
struct State {
    panes: Vec<Option<Pane>>,
    /// The last error message or summary, UTF-8.
    text: String,
}

thread_local! {
    static STATE: RefCell<State> = RefCell::default();
}

fn with<R>(f: impl FnOnce(&mut State) -> R) -> R {
    STATE.with(|s| f(&mut s.borrow_mut()))
}

/// Runs `f` on pane `h`; an unknown handle is `fallback`.
fn on<R>(h: i32, fallback: R, f: impl FnOnce(&mut Pane, &mut String) -> R) -> R {
    with(|s| {
        let State { panes, text } = s;
        match usize::try_from(h)
            .ok()
            .and_then(|h| panes.get_mut(h)?.as_mut())
        {
            Some(p) => f(p, text),
            None => {
                *text = format!("no pane {h}");
                fallback
            }
        }
    })
}

fn scene_kind(scene: u32) -> SceneKind {
    match scene {
        0 => SceneKind::TaylorGreen,
        1 => SceneKind::DoubleShearLayer,
        _ => SceneKind::DamBreak,
    }
}

/// The driver's default resolution (`k` = 0) and end time (`k` = 1) of `scene` (numbered as
/// for [`sphi_new`]).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_scene_default(scene: u32, k: u32) -> f64 {
    let (n, t_end) = scene_kind(scene).defaults();
    if k == 0 { n as f64 } else { t_end }
}

/// A new pane: `scene` 0 Taylor–Green, 1 double shear layer, 2 dam break; `filter` 0 rational-9,
/// 1 wendland-c6; `baseline` 1 for textbook SPH. Its handle, or −1 with the refusal in the
/// text buffer.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_new(
    scene: u32,
    filter: u32,
    order: u32,
    baseline: u32,
    resolution: u32,
    t_end: f64,
    outputs: u32,
) -> i32 {
    let scene = scene_kind(scene);
    let filter = match filter {
        0 => FilterKind::Rational9,
        _ => FilterKind::WendlandC6,
    };
    let cfg = Config {
        scene,
        filter,
        order: order as usize,
        baseline: baseline != 0,
        resolution: resolution as usize,
        t_end,
        outputs: outputs as usize,
    };
    let made = Pane::new(cfg);
    with(|s| match made {
        Ok(p) => {
            s.panes.push(Some(p));
            (s.panes.len() - 1) as i32
        }
        Err(e) => {
            s.text = e.to_string();
            -1
        }
    })
}

/// Frees pane `h`.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_drop(h: i32) {
    with(|s| {
        if let Some(p) = usize::try_from(h).ok().and_then(|h| s.panes.get_mut(h)) {
            *p = None;
        }
    });
}

/// Up to `max_steps` steps of pane `h`: the steps taken, or −1 when the run stopped (the
/// reason in the text buffer; every later call gives it again).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_advance(h: i32, max_steps: u32) -> i32 {
    on(h, -1, |p, text| match p.advance(max_steps as usize) {
        Ok(n) => n as i32,
        Err(e) => {
            *text = e.to_string();
            -1
        }
    })
}

/// Whether pane `h` reached its end time or stopped (1) or not (0).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_done(h: i32) -> u32 {
    on(h, 1, |p, _| u32::from(p.done()))
}

/// Simulated time of pane `h`.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_time(h: i32) -> f64 {
    on(h, f64::NAN, |p, _| p.time())
}

/// Steps taken by pane `h`.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_steps(h: i32) -> u32 {
    on(h, 0, |p, _| p.steps() as u32)
}

/// Particles of pane `h`.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_len(h: i32) -> u32 {
    on(h, 0, |p, _| p.len() as u32)
}

/// Σ ½ m |u|² of pane `h`'s fluid (NaN, the reason in the text buffer, on overflow).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_kinetic_energy(h: i32) -> f64 {
    on(h, f64::NAN, |p, text| {
        p.kinetic_energy().unwrap_or_else(|e| {
            *text = e.to_string();
            f64::NAN
        })
    })
}

/// The exact kinetic energy of pane `h`'s scene now (NaN where it has none).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_exact_kinetic_energy(h: i32) -> f64 {
    on(h, f64::NAN, |p, _| {
        p.exact_kinetic_energy().unwrap_or(f64::NAN)
    })
}

/// The relative L2 velocity error of pane `h` now (NaN where the scene has no analytic
/// solution).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_l2_error(h: i32) -> f64 {
    on(h, f64::NAN, |p, text| match p.l2_error() {
        Ok(e) => e.unwrap_or(f64::NAN),
        Err(e) => {
            *text = e.to_string();
            f64::NAN
        }
    })
}

/// Puts pane `h`'s summary at its last output time into the text buffer; its length, or −1.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_summary(h: i32) -> i32 {
    on(h, -1, |p, text| match p.summary() {
        Ok(s) => {
            *text = s;
            text.len() as i32
        }
        Err(e) => {
            *text = e.to_string();
            -1
        }
    })
}

/// Refreshes pane `h`'s drawing buffers; a pointer to its positions (x, y interleaved,
/// 2 × [`sphi_len`] f64), valid until the next call into the module.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_positions(h: i32) -> *const f64 {
    on(h, core::ptr::null(), |p, _| p.draw_buffers().0.as_ptr())
}

/// A pointer to pane `h`'s speeds ([`sphi_len`] f64; NaN for a wall particle) as of the last
/// [`sphi_positions`].
#[unsafe(no_mangle)]
pub extern "C" fn sphi_speeds(h: i32) -> *const f64 {
    on(h, core::ptr::null(), |p, _| p.speeds().as_ptr())
}

/// The velocity scale of pane `h`'s scene (for colours).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_speed_scale(h: i32) -> f64 {
    on(h, f64::NAN, |p, _| p.speed_scale())
}

/// The particle spacing Δx of pane `h`.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_spacing(h: i32) -> f64 {
    on(h, f64::NAN, |p, _| p.spacing())
}

/// Coordinate `k` of pane `h`'s domain box: 0 x_lo, 1 y_lo, 2 x_hi, 3 y_hi (NaN beyond).
#[unsafe(no_mangle)]
pub extern "C" fn sphi_bounds(h: i32, k: u32) -> f64 {
    on(h, f64::NAN, |p, _| {
        p.bounds().get(k as usize).copied().unwrap_or(f64::NAN)
    })
}

/// The text buffer: the last error message or summary.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_text() -> *const u8 {
    with(|s| s.text.as_ptr())
}

/// The text buffer's length in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn sphi_text_len() -> u32 {
    with(|s| s.text.len() as u32)
}

/// The text buffer as a string (for native callers and tests).
pub fn text() -> String {
    with(|s| s.text.clone())
}
