//! The clock the run-time benchmarks read (shared by `benches/dynamics.rs` and
//! `benches/anatomy.rs`).

use std::time::{Duration, Instant};

/// The clock the benchmarks read: this thread's CPU time on Linux (so that time spent
/// descheduled while other builds share the two cores is not counted), wall time elsewhere or
/// with `FLATARM_BENCH_WALL=1`.
pub enum Clock {
    /// Wall time.
    Wall(Instant),
    /// Thread CPU time.
    #[cfg(target_os = "linux")]
    Cpu(Duration),
}

#[cfg(target_os = "linux")]
mod cpu_clock {
    use std::time::Duration;

    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }

    unsafe extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }

    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;

    /// CPU time consumed by the calling thread.
    pub fn thread_cpu_time() -> Duration {
        let mut ts = Timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec; the call writes only into it.
        let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
        Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
    }
}

/// Whether to read wall time instead.
pub fn use_wall_clock() -> bool {
    cfg!(not(target_os = "linux"))
        || std::env::var_os("FLATARM_BENCH_WALL").is_some_and(|v| v == "1")
}

impl Clock {
    /// Now, on the chosen clock.
    pub fn now() -> Self {
        #[cfg(target_os = "linux")]
        if !use_wall_clock() {
            return Clock::Cpu(cpu_clock::thread_cpu_time());
        }
        Clock::Wall(Instant::now())
    }

    /// Time since `self`, on the same clock.
    pub fn elapsed(&self) -> Duration {
        match self {
            Clock::Wall(t) => t.elapsed(),
            #[cfg(target_os = "linux")]
            Clock::Cpu(t) => cpu_clock::thread_cpu_time().saturating_sub(*t),
        }
    }
}
