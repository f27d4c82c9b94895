//! What a run will cost, estimated before it starts from the same time step and margins the
//! model uses: an upper bound on the time steps, the memory and the output on disk. A
//! configuration that passes every range check but exceeds a bound is refused with the numbers.

use super::cli::Config;
use sphi::model::TimeStepLimits;
use sphi_support::files::VtkSeries;
use std::fmt;
use std::path::Path;

/// Resident memory per particle, with a margin of about 2: Taylor–Green with rational-9
/// n = 4 and rayon grew from 17.0 to 48.3 MiB between N = 100 and 200 (`/usr/bin/time -v`),
/// 1.07 KiB per particle.
const BYTES_PER_PARTICLE: u64 = 2048;

/// Time steps a run may take.
const MAX_STEPS: f64 = 1e7;

/// Particle-steps a run may take: about a day at the driver's fastest, 1e6 particle-steps/s.
const MAX_PARTICLE_STEPS: f64 = 1e11;

/// The scalar and vector fields of every VTK frame the driver writes (see `report.rs`).
pub(crate) const FRAME_FIELDS: (usize, usize) = (6, 1);

/// Room for the CSV tables and PNG figures beside the frames.
const OTHER_OUTPUT: u64 = 16 << 20;

/// The cost of a run, as printed before it starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Particles, walls included.
    pub particles: usize,
    /// An upper bound on the time steps: t_end over the smallest step the model can take (at
    /// the largest speed a step accepts), plus two per output time the run stops at.
    pub steps: u64,
    /// That smallest step.
    pub dt_min: f64,
    /// The limit that sets it (`acoustic`, `viscous`, `diffusion`, `body`).
    pub binding: &'static str,
    /// Resident memory, about.
    pub memory: u64,
    /// Output on disk, at most.
    pub disk: u64,
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} particles, at most {} steps (dt >= {:.3e}, the {} limit), about {} MiB of memory and at most {} MiB of output",
            self.particles,
            self.steps,
            self.dt_min,
            self.binding,
            self.memory.div_ceil(1 << 20),
            self.disk.div_ceil(1 << 20)
        )
    }
}

/// The estimate of `cfg` with `particles` particles and the model's smallest time step
/// `limits` ([`sphi::model::Model::worst_time_step_limits`]); refused where it exceeds the
/// step budget, the machine's available memory or the free space under `cfg.out`.
pub fn estimate(
    cfg: &Config,
    particles: usize,
    limits: TimeStepLimits<f64>,
) -> Result<Estimate, String> {
    let (dt, binding) = (limits.dt(), limits.binding());
    let steps = (cfg.t_end / dt).ceil() + 2.0 * cfg.outputs as f64;
    let advice = match binding {
        "acoustic" => "raise --cfl or --mach, or lower --t-end",
        "viscous" => "lower --resolution or --t-end (the viscous limit falls with h²)",
        "diffusion" => "lower --diffusion, --resolution or --t-end",
        _ => "lower --resolution or --t-end",
    };
    if !(steps.is_finite() && steps <= MAX_STEPS) {
        return Err(format!(
            "the run would take up to {steps:.3e} time steps (t_end {} over dt {dt:.3e}, the {binding} limit), more than {MAX_STEPS:.0e}: {advice}",
            cfg.t_end
        ));
    }
    let particle_steps = steps * particles as f64;
    if particle_steps > MAX_PARTICLE_STEPS {
        return Err(format!(
            "the run would take up to {particle_steps:.3e} particle-steps ({particles} particles, {steps:.3e} steps of dt {dt:.3e}, the {binding} limit), more than {MAX_PARTICLE_STEPS:.0e} (about a day): {advice}"
        ));
    }
    let memory = particles as u64 * BYTES_PER_PARTICLE;
    if let Some(have) = available_memory()
        && memory > have
    {
        return Err(format!(
            "{particles} particles need about {} MiB, more than the {} MiB available: lower --resolution",
            memory >> 20,
            have >> 20
        ));
    }
    let frames = cfg.outputs as u64 + 1;
    let (scalars, vectors) = FRAME_FIELDS;
    let frame = VtkSeries::frame_bytes_bound(particles, scalars, vectors);
    let disk = frames
        .saturating_mul(frame)
        .saturating_add(VtkSeries::collection_bytes_bound(frames))
        .saturating_add(OTHER_OUTPUT);
    if let Some(free) = available_disk(&cfg.out)
        && disk > free
    {
        return Err(format!(
            "{frames} output frames of up to {} MiB each need up to {} MiB, more than the {} MiB free under {}: lower --outputs or --resolution",
            frame.div_ceil(1 << 20),
            disk >> 20,
            free >> 20,
            cfg.out.display()
        ));
    }
    Ok(Estimate {
        particles,
        steps: steps as u64,
        dt_min: dt,
        binding,
        memory,
        disk,
    })
}

/// `MemAvailable` of `/proc/meminfo`, where there is one.
pub(crate) fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Bytes free to an unprivileged user on the file system of `dir` (`statvfs`), where the
/// platform has it.
#[cfg(unix)]
pub(crate) fn available_disk(dir: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let path = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    // SAFETY: `statvfs` writes only into the zeroed struct it is given and reads the
    // NUL-terminated path, which lives until the call returns.
    let mut s: libc::statvfs = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::statvfs(path.as_ptr(), &mut s) };
    (rc == 0).then(|| (s.f_bavail as u64).saturating_mul(s.f_frsize as u64))
}

#[cfg(not(unix))]
pub(crate) fn available_disk(_: &Path) -> Option<u64> {
    None
}
