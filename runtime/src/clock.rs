//! Simulated time. The runtime never reads the wall clock: a [`Clock`] is passed in, and
//! every run replays exactly.

use std::fmt;

/// A point in simulated time, in nanoseconds since the start of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Time(pub u64);

impl Time {
    pub const ZERO: Time = Time(0);

    pub fn from_secs_f64(secs: f64) -> Time {
        Time(nanos_of(secs))
    }

    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 / 1e9
    }

    /// Time passed since `earlier` (zero if `earlier` is later).
    pub fn since(self, earlier: Time) -> u64 {
        self.0.saturating_sub(earlier.0)
    }
}

impl fmt::Display for Time {
    /// `1.20s`: centiseconds are enough at tick rates up to 100 Hz.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let centis = (self.0 + 5_000_000) / 10_000_000;
        write!(f, "{}.{:02}s", centis / 100, centis % 100)
    }
}

/// A duration in seconds as whole nanoseconds; negative and NaN durations are zero.
pub fn nanos_of(secs: f64) -> u64 {
    if secs.is_nan() || secs <= 0.0 {
        0
    } else if secs >= u64::MAX as f64 / 1e9 {
        u64::MAX
    } else {
        (secs * 1e9).round() as u64
    }
}

/// Where a tree learns the time. The simulator's clock implements it too.
pub trait Clock {
    fn now(&self) -> Time;
}

/// A clock that moves only when told to: by one tick period per tick.
#[derive(Debug, Clone)]
pub struct SimClock {
    now: Time,
    period: u64,
}

impl SimClock {
    /// A clock at zero that advances `1 / hz` seconds per tick.
    pub fn at_rate(hz: f64) -> SimClock {
        SimClock { now: Time::ZERO, period: nanos_of(1.0 / hz).max(1) }
    }

    pub fn period(&self) -> u64 {
        self.period
    }

    pub fn advance(&mut self) {
        self.now = Time(self.now.0.saturating_add(self.period));
    }
}

impl Clock for SimClock {
    fn now(&self) -> Time {
        self.now
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ten_hertz_is_exactly_a_tenth_of_a_second() {
        let mut clock = SimClock::at_rate(10.0);
        for _ in 0..12 {
            clock.advance();
        }
        assert_eq!(clock.now(), Time(1_200_000_000));
        assert_eq!(clock.now().to_string(), "1.20s");
        assert_eq!(nanos_of(-1.0), 0);
        assert_eq!(nanos_of(f64::NAN), 0);
    }
}
