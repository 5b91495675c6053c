//! Time limits that hold in every phase: a [`Deadline`] read by wall clock or by the process's
//! CPU time, a cheap [`Poll`] for the inner loops of grounding and search, and a [`Watchdog`]
//! thread for phases that cannot poll (parsing, in a caller's code).
//!
//! Fast Downward's driver limits CPU time (`setrlimit(RLIMIT_CPU)`); apf counts wall-clock
//! time by default, which is what a robot waiting for a plan experiences, and offers CPU time
//! as the other [`Clock`]. CPU time is the whole process's, counted from its start, as
//! `RLIMIT_CPU` counts it.
//!
//! ```
//! use apf_pddl::deadline::{Clock, Deadline};
//! use std::time::{Duration, Instant};
//! let deadline = Deadline::new(Clock::Wall, Instant::now(), Some(Duration::from_secs(60)));
//! assert!(!deadline.expired());
//! assert!(Deadline::none().check().is_ok());
//! ```

use std::cell::Cell;
use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Which clock a time limit counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Clock {
    /// Wall-clock time since the deadline's start instant.
    #[default]
    Wall,
    /// CPU time of the whole process since it started, as Fast Downward's driver counts it.
    Cpu,
}

impl Clock {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Clock::Wall => "wall",
            Clock::Cpu => "cpu",
        }
    }
}

impl fmt::Display for Clock {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Clock {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "wall" => Ok(Clock::Wall),
            "cpu" => Ok(Clock::Cpu),
            _ => Err(format!("unknown clock `{text}`; expected wall or cpu")),
        }
    }
}

/// The time limit ran out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the time limit was reached")]
pub struct OutOfTime;

/// A point in time after which work stops.
#[derive(Clone, Copy, Debug)]
pub struct Deadline {
    clock: Clock,
    start: Instant,
    limit: Option<Duration>,
}

impl Deadline {
    /// No limit.
    pub fn none() -> Self {
        Deadline {
            clock: Clock::Wall,
            start: Instant::now(),
            limit: None,
        }
    }

    /// `limit` by `clock`; wall-clock time counts from `start` (CPU time from the process's
    /// start).
    pub fn new(clock: Clock, start: Instant, limit: Option<Duration>) -> Self {
        Deadline {
            clock,
            start,
            limit,
        }
    }

    /// The limit, if any.
    pub fn limit(&self) -> Option<Duration> {
        self.limit
    }

    /// The clock it counts.
    pub fn clock(&self) -> Clock {
        self.clock
    }

    /// Time used so far by its clock.
    pub fn elapsed(&self) -> Duration {
        match self.clock {
            Clock::Wall => self.start.elapsed(),
            Clock::Cpu => process_cpu_time().unwrap_or_else(|| self.start.elapsed()),
        }
    }

    /// Time left, `None` without a limit.
    pub fn remaining(&self) -> Option<Duration> {
        self.limit.map(|limit| limit.saturating_sub(self.elapsed()))
    }

    /// Whether the limit has been reached.
    pub fn expired(&self) -> bool {
        self.limit.is_some_and(|limit| self.elapsed() >= limit)
    }

    /// `Err(OutOfTime)` once the limit has been reached.
    pub fn check(&self) -> Result<(), OutOfTime> {
        if self.expired() {
            Err(OutOfTime)
        } else {
            Ok(())
        }
    }

    /// A thread that calls `on_expiry` once the limit plus `grace` has passed, unless the
    /// returned [`Watchdog`] is dropped first: a backstop for work that does not poll. `None`
    /// without a limit.
    pub fn watchdog(
        &self,
        grace: Duration,
        on_expiry: impl FnOnce() + Send + 'static,
    ) -> Option<Watchdog> {
        let limit = self.limit? + grace;
        let done = Arc::new(AtomicBool::new(false));
        let watched = Arc::clone(&done);
        let deadline = *self;
        std::thread::Builder::new()
            .name("apf-deadline".into())
            .spawn(move || loop {
                if watched.load(Ordering::Acquire) {
                    return;
                }
                let used = deadline.elapsed();
                if used >= limit {
                    on_expiry();
                    return;
                }
                // CPU time never runs faster than the wall clock for this single-threaded
                // work, so sleeping for what is left never oversleeps the limit; waking at
                // least every 50 ms keeps a dropped watchdog from lingering.
                std::thread::sleep((limit - used).min(Duration::from_millis(50)));
            })
            .ok()?;
        Some(Watchdog { done })
    }
}

/// Stops its [`Deadline::watchdog`] thread when dropped.
#[derive(Debug)]
pub struct Watchdog {
    done: Arc<AtomicBool>,
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Release);
    }
}

/// A deadline read every `stride` calls of [`Poll::tick`], so that inner loops can ask
/// without a clock read each time; once expired it stays expired.
#[derive(Debug)]
pub struct Poll {
    deadline: Deadline,
    stride: u32,
    counter: Cell<u32>,
    expired: Cell<bool>,
}

impl Poll {
    /// Reads `deadline` every `stride` ticks (wall-clock reads cost ~25 ns, CPU-time reads a
    /// system call: strides of hundreds keep either below a percent of grounding's work).
    pub fn new(deadline: Deadline, stride: u32) -> Self {
        Poll {
            deadline,
            stride: stride.max(1),
            counter: Cell::new(0),
            expired: Cell::new(deadline.expired()),
        }
    }

    /// The deadline polled.
    pub fn deadline(&self) -> &Deadline {
        &self.deadline
    }

    /// `Err(OutOfTime)` once the deadline has passed (noticed within `stride` ticks).
    pub fn tick(&self) -> Result<(), OutOfTime> {
        if self.expired.get() {
            return Err(OutOfTime);
        }
        if self.deadline.limit.is_none() {
            return Ok(());
        }
        let counter = self.counter.get() + 1;
        self.counter.set(counter);
        if counter % self.stride == 0 && self.deadline.expired() {
            self.expired.set(true);
            return Err(OutOfTime);
        }
        Ok(())
    }

    /// Whether a tick has seen the deadline pass.
    pub fn is_expired(&self) -> bool {
        self.expired.get()
    }
}

/// CPU time the process has used (all threads), `None` where the platform cannot say.
pub fn process_cpu_time() -> Option<Duration> {
    #[cfg(unix)]
    {
        let mut time = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `clock_gettime` writes one `timespec` through the valid pointer given.
        let status = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut time) };
        (status == 0).then(|| Duration::new(time.tv_sec as u64, time.tv_nsec as u32))
    }
    #[cfg(not(unix))]
    {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_zero_limit_is_expired_at_once_and_no_limit_never() {
        let zero = Deadline::new(Clock::Wall, Instant::now(), Some(Duration::ZERO));
        assert_eq!(zero.check(), Err(OutOfTime));
        assert!(Poll::new(zero, 1000).tick().is_err());
        let none = Deadline::none();
        let poll = Poll::new(none, 1);
        assert!((0..1000).all(|_| poll.tick().is_ok()));
    }

    #[test]
    fn cpu_time_grows_with_work() {
        // Busy until 20 ms of CPU time are used: on a loaded machine that takes longer than
        // 20 ms of wall time, so the loop is bounded by CPU time, not by the wall clock.
        let before = process_cpu_time().expect("unix has a CPU clock");
        let wall = Instant::now();
        let mut x = 0u64;
        while process_cpu_time().expect("unix has a CPU clock") - before < Duration::from_millis(20)
        {
            assert!(
                wall.elapsed() < Duration::from_secs(30),
                "CPU time does not grow"
            );
            for _ in 0..10_000 {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
            }
        }
        std::hint::black_box(x);
    }

    #[test]
    fn the_watchdog_fires_after_the_limit_and_not_once_dropped() {
        let fired = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&fired);
        let deadline = Deadline::new(Clock::Wall, Instant::now(), Some(Duration::from_millis(20)));
        let watchdog =
            deadline.watchdog(Duration::ZERO, move || flag.store(true, Ordering::SeqCst));
        std::thread::sleep(Duration::from_millis(200));
        assert!(fired.load(Ordering::SeqCst));
        drop(watchdog);
        let quiet = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&quiet);
        let deadline = Deadline::new(
            Clock::Wall,
            Instant::now(),
            Some(Duration::from_millis(100)),
        );
        drop(deadline.watchdog(Duration::ZERO, move || flag.store(true, Ordering::SeqCst)));
        std::thread::sleep(Duration::from_millis(250));
        assert!(!quiet.load(Ordering::SeqCst));
    }
}
