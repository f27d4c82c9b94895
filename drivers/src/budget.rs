//! What a run will cost, estimated before it starts from the same time step and margins the
//! model uses: an upper bound on the time steps, the memory and the output on disk. A
//! configuration that passes every range check but exceeds a bound is refused with the numbers.
//! Both drivers use it: each describes its run as a [`Run`] (`sph2d::Config::budget`,
//! `sph3d::Config::budget`).

use sphi::model::TimeStepLimits;
use sphi_support::files::VtkSeries;
use std::fmt;
use std::path::Path;

/// Resident memory per particle in 2D, with a margin of about 2: Taylor–Green with rational-9
/// n = 4 and rayon grew from 17.0 to 48.3 MiB between N = 100 and 200 (`/usr/bin/time -v`),
/// 1.07 KiB per particle.
pub const BYTES_PER_PARTICLE_2D: u64 = 2048;

/// Resident memory per particle in 3D, with a margin of about 2: the Taylor–Green vortex with
/// rational-9 n = 1, h/Δx 3 and rayon grew from 66.4 to 213.0 MiB between 16³ and 24³
/// (`/usr/bin/time -v`), 15.4 KiB per particle (its Verlet lists hold about 1200 candidates each).
pub const BYTES_PER_PARTICLE_3D: u64 = 32 << 10;

/// Time steps a run may take.
const MAX_STEPS: f64 = 1e7;

/// Particle-steps a run may take: about a day at the driver's fastest, 1e6 particle-steps/s.
const MAX_PARTICLE_STEPS: f64 = 1e11;

/// Room for the CSV tables and PNG figures beside the frames.
const OTHER_OUTPUT: u64 = 16 << 20;

/// What a run is, as far as its cost goes.
#[derive(Clone, Copy, Debug)]
pub struct Run<'a> {
    /// The end time.
    pub t_end: f64,
    /// The output times the run stops at.
    pub outputs: usize,
    /// The VTK frames it writes.
    pub frames: u64,
    /// The scalar and vector fields of each frame.
    pub frame_fields: (usize, usize),
    /// Resident memory per particle ([`BYTES_PER_PARTICLE_2D`], [`BYTES_PER_PARTICLE_3D`]).
    pub bytes_per_particle: u64,
    /// The output directory (its file system's free space bounds the output).
    pub out: &'a Path,
}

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

/// The estimate of `run` with `particles` particles and the model's smallest time step
/// `limits` ([`sphi::model::Model::worst_time_step_limits`]); refused where it exceeds the
/// step budget, the machine's available memory or the free space under `run.out`.
pub fn estimate(
    run: &Run<'_>,
    particles: usize,
    limits: TimeStepLimits<f64>,
) -> Result<Estimate, String> {
    let (dt, binding) = (limits.dt(), limits.binding());
    let steps = (run.t_end / dt).ceil() + 2.0 * run.outputs as f64;
    let advice = match binding {
        "acoustic" => "raise --cfl or --mach, or lower --t-end",
        "viscous" => "lower --resolution or --t-end (the viscous limit falls with h²)",
        "diffusion" => "lower --diffusion, --resolution or --t-end",
        _ => "lower --resolution or --t-end",
    };
    if !(steps.is_finite() && steps <= MAX_STEPS) {
        return Err(format!(
            "the run would take up to {steps:.3e} time steps (t_end {} over dt {dt:.3e}, the {binding} limit), more than {MAX_STEPS:.0e}: {advice}",
            run.t_end
        ));
    }
    let particle_steps = steps * particles as f64;
    if particle_steps > MAX_PARTICLE_STEPS {
        return Err(format!(
            "the run would take up to {particle_steps:.3e} particle-steps ({particles} particles, {steps:.3e} steps of dt {dt:.3e}, the {binding} limit), more than {MAX_PARTICLE_STEPS:.0e} (about a day): {advice}"
        ));
    }
    let memory = memory(particles, run.bytes_per_particle)?;
    let frames = run.frames;
    let (scalars, vectors) = run.frame_fields;
    let frame = VtkSeries::frame_bytes_bound(particles, scalars, vectors);
    let disk = frames
        .saturating_mul(frame)
        .saturating_add(VtkSeries::collection_bytes_bound(frames))
        .saturating_add(OTHER_OUTPUT);
    if let Some(free) = available_disk(run.out)
        && disk > free
    {
        return Err(format!(
            "{frames} output frames of up to {} MiB each need up to {} MiB, more than the {} MiB free under {}: lower --outputs or --resolution",
            frame.div_ceil(1 << 20),
            disk >> 20,
            free >> 20,
            run.out.display()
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

/// The resident memory of `particles` particles at `bytes_per_particle`, refused where it exceeds
/// the machine's available memory: a driver can call it before it builds the particle set.
pub fn memory(particles: usize, bytes_per_particle: u64) -> Result<u64, String> {
    let memory = (particles as u64).saturating_mul(bytes_per_particle);
    match available_memory() {
        Some(have) if memory > have => Err(format!(
            "{particles} particles need about {} MiB, more than the {} MiB available: lower --resolution",
            memory >> 20,
            have >> 20
        )),
        _ => Ok(memory),
    }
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
