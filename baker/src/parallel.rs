//! One work queue for the baker's independent jobs: job `i` of `n` runs on whichever of
//! `threads` workers takes it next, and the results come back in job order, so what a command
//! writes does not depend on the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};

/// The machine's worker count (1 if it cannot be read): the default `threads` of the commands.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `[f(0), f(1), …, f(n − 1)]`, computed on `threads` threads (at least one, at most `n`);
/// `progress(done, n)` runs on the calling thread after each job finishes. A panic in `f`
/// propagates to the caller.
pub fn map<T: Send>(
    n: usize,
    threads: usize,
    f: impl Fn(usize) -> T + Sync,
    mut progress: impl FnMut(usize, usize),
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let mut out: Vec<Option<T>> = (0..n).map(|_| None).collect();
    std::thread::scope(|s| {
        let (tx, rx) = std::sync::mpsc::channel::<(usize, T)>();
        for _ in 0..threads.max(1).min(n) {
            let (tx, next, f) = (tx.clone(), &next, &f);
            s.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n || tx.send((i, f(i))).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for (done, (i, v)) in rx.iter().enumerate() {
            out[i] = Some(v);
            progress(done + 1, n);
        }
    });
    out.into_iter()
        .map(|v| v.expect("every job ran: the workers stop only past the last index"))
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn results_come_back_in_job_order_for_any_thread_count() {
        for threads in [0, 1, 2, 7] {
            let mut calls = 0;
            let v = super::map(
                50,
                threads,
                |i| i * i,
                |done, n| {
                    calls += 1;
                    assert_eq!((done, n), (calls, 50));
                },
            );
            assert_eq!(v, (0..50).map(|i| i * i).collect::<Vec<_>>());
            assert_eq!(calls, 50);
        }
        assert!(super::map(0, 2, |i| i, |_, _| {}).is_empty());
    }
}
