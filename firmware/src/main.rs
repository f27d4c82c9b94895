//! SPH-i on an emulated Cortex-M4F: runs [`sphi_firmware::compute::run`] (kernels, operators,
//! model steps) in f32 without an allocator, prints every result over semihosting as `value <label> <index> <bits>`, then the
//! stack high-water mark (by painting) and the SysTick ticks of the operator passes, and exits
//! with status 0 (1 on an error, which it prints first). Started with the semihosting argument
//! `provoke-panic`, it first panics on purpose (an out-of-bounds index), to show that the panic
//! handler of this very binary is reachable and reports.
#![no_std]
#![no_main]

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use sphi_firmware::compute::{self, Clock, Sink};

/// Printed over semihosting, one line per result.
struct Semihosting;

impl Sink for Semihosting {
    fn value(&mut self, label: &str, i: usize, v: f32) {
        hprintln!("value {} {} {:08x}", label, i, v.to_bits());
    }
    fn note(&mut self, key: &str, text: core::fmt::Arguments<'_>) {
        hprintln!("note {} {}", key, text);
    }
}

/// SysTick counting down from 2²⁴ − 1 at the core clock, its wraps counted by polling (each
/// pass is far shorter than a wrap).
struct SysTick {
    syst: cortex_m::peripheral::SYST,
    last: u32,
    total: u64,
}

impl Clock for SysTick {
    fn now(&mut self) -> u64 {
        let v = cortex_m::peripheral::SYST::get_current();
        let elapsed = if v <= self.last {
            self.last - v
        } else {
            self.last + (0x00ff_ffff - v) + 1
        };
        self.last = v;
        self.total += elapsed as u64;
        let _ = &self.syst;
        self.total
    }
}

const PAINT: u32 = 0x5a5a_a5a5;

unsafe extern "C" {
    static mut __sheap: u32;
    static _stack_start: u32;
}

/// Fills the free RAM between the end of the static data and the current stack pointer (less
/// a margin) with a pattern.
fn paint() {
    let lo = &raw mut __sheap as usize;
    let sp = cortex_m::register::msp::read() as usize - 256;
    let mut a = lo;
    while a < sp {
        // SAFETY: [lo, sp) is free RAM below the live stack, owned by nobody.
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
}

/// Bytes of stack used: from the stack's top down to the lowest word the pattern lost.
fn high_water() -> usize {
    let lo = &raw mut __sheap as usize;
    let top = &raw const _stack_start as usize;
    let mut a = lo;
    // SAFETY: reads of the painted region, which nothing else owns.
    while a < top && unsafe { core::ptr::read_volatile(a as *const u32) } == PAINT {
        a += 4;
    }
    top - a
}

/// Whether the semihosting command line (QEMU's `-semihosting-config arg=…`) has `word` as one
/// of its space-separated words. One binary serves both runs, so the test needs one build.
fn command_line_says(word: &[u8]) -> bool {
    let mut buf = [0u8; 128];
    // SYS_GET_CMDLINE reads a block {buffer, length} and writes the length it used back.
    let mut block = [buf.as_mut_ptr() as usize, buf.len()];
    // SAFETY: the block names a live buffer of the length given, as the call requires.
    let failed = unsafe {
        cortex_m_semihosting::syscall1(
            cortex_m_semihosting::nr::GET_CMDLINE,
            block.as_mut_ptr() as usize,
        )
    } != 0;
    let len = block[1].min(buf.len());
    !failed && buf[..len].split(|&b| b == b' ').any(|w| w == word)
}

#[entry]
fn main() -> ! {
    paint();
    let mut core = cortex_m::Peripherals::take().unwrap();
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(0x00ff_ffff);
    core.SYST.clear_current();
    core.SYST.enable_counter();
    let mut clock = SysTick {
        syst: core.SYST,
        last: 0x00ff_ffff,
        total: 0,
    };
    if command_line_says(b"provoke-panic") {
        let v: [u32; 2] = [1, 2];
        let i = clock.now() as usize + 7; // not known at compile time
        hprintln!("note provoking {}", v[i]);
    }
    // Calibration: `asm::delay(n)` (cortex-m 0.7.7) runs its two-instruction loop n + 1 times,
    // so this is 10⁶ instructions.
    let t0 = clock.now();
    cortex_m::asm::delay(499_999);
    let t1 = clock.now();
    hprintln!("note ticks_per_million_instructions {}", t1 - t0);
    let status = match compute::run(&mut Semihosting, &mut clock) {
        Ok(()) => {
            hprintln!("note stack_bytes {}", high_water());
            hprintln!("done");
            debug::EXIT_SUCCESS
        }
        Err(e) => {
            hprintln!("error {}", e);
            debug::EXIT_FAILURE
        }
    };
    debug::exit(status);
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panicked: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
