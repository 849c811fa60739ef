//! Per-stage timing for the crate's profiling probes (test builds only).
//!
//! `span(label, f)` runs `f`; in test builds with the probe switched on it
//! also adds `f`'s wall time to `label`'s total on this thread. In other
//! builds it is `f()` and compiles to nothing else.

#[cfg(not(test))]
pub(crate) use noop::span;
#[cfg(test)]
pub(crate) use recording::{record, span, thread_cpu_s, totals};

#[cfg(test)]
mod recording {
    use std::cell::{Cell, RefCell};

    thread_local! {
        static ON: Cell<bool> = const { Cell::new(false) };
        static LOG: RefCell<Vec<(&'static str, f64)>> = const { RefCell::new(Vec::new()) };
    }

    #[inline]
    pub(crate) fn span<R>(label: &'static str, f: impl FnOnce() -> R) -> R {
        if !ON.with(Cell::get) {
            return f();
        }
        let t0 = std::time::Instant::now();
        let r = f();
        let dt = t0.elapsed().as_secs_f64();
        LOG.with(|l| {
            let mut l = l.borrow_mut();
            match l.iter_mut().find(|(k, _)| *k == label) {
                Some(e) => e.1 += dt,
                None => l.push((label, dt)),
            }
        });
        r
    }

    /// CPU seconds this thread has run (Linux `/proc/thread-self/schedstat`;
    /// 0 elsewhere): unlike wall time, not inflated by other processes.
    pub(crate) fn thread_cpu_s() -> f64 {
        std::fs::read_to_string("/proc/thread-self/schedstat")
            .ok()
            .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
            .map_or(0.0, |ns| ns * 1e-9)
    }

    /// Switches recording on (clearing the totals) or off.
    pub(crate) fn record(on: bool) {
        ON.with(|c| c.set(on));
        LOG.with(|l| l.borrow_mut().clear());
    }

    /// Totals per label since `record(true)`, in first-seen order.
    pub(crate) fn totals() -> Vec<(&'static str, f64)> {
        LOG.with(|l| l.borrow().clone())
    }
}

#[cfg(not(test))]
mod noop {
    #[inline(always)]
    pub(crate) fn span<R>(_label: &'static str, f: impl FnOnce() -> R) -> R {
        f()
    }
}
