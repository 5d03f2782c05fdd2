//! The worker threads of a run: one pool for the whole process, started first thing.
//!
//! Why a pool and not threads per job: on the small virtual machines this tool is timed on,
//! a freshly spawned thread is put on its parent's core and waits there for the parent to
//! yield or for the load balancer (about a millisecond) before it runs beside it; a run has
//! several short parallel phases (reading shapes, building tables, solving, printing), and
//! each lost that millisecond. The pool's workers are started before the case is even read,
//! each kept on a core of its own among those the process may run on, other than the
//! starting thread's (Linux), and sleep between jobs; waking a sleeping worker takes tens of
//! microseconds. `VIVPEAK_THREADS=1` runs everything on the calling thread, with no pool.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

static POOL: OnceLock<Option<rayon::ThreadPool>> = OnceLock::new();

/// The number of threads a run may use: `VIVPEAK_THREADS` when set to a positive integer
/// (e.g. 1 when many cases run side by side), else the cores the process may run on.
pub fn threads() -> usize {
    std::env::var("VIVPEAK_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Starts the pool (idempotent; the first parallel job starts it otherwise). The binary
/// calls it before parsing its arguments so that the workers are in place in time.
pub fn start() {
    pool();
}

/// The pool, `None` on one thread (or when the system refuses threads: then everything
/// runs on the calling thread, as with `VIVPEAK_THREADS=1`).
fn pool() -> Option<&'static rayon::ThreadPool> {
    POOL.get_or_init(|| {
        let n = threads();
        if n <= 1 {
            return None;
        }
        // The calling thread works too: the pool holds the others, placed first on the
        // cores other than the caller's.
        let mut cores = allowed_cores();
        if let Some(k) = current_core().and_then(|c| cores.iter().position(|&x| x == c)) {
            cores.rotate_left(k + 1);
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n - 1)
            .thread_name(|i| format!("vivpeak-{i}"))
            .start_handler(move |i| {
                if cores.len() >= 2 {
                    place(cores[i % cores.len()]);
                }
            })
            .build()
            .ok()
    })
    .as_ref()
}

/// `f(0..n)` on up to `threads` threads of the pool, results in order. Tasks are handed out
/// in index order as threads come free (callers put the largest first).
pub fn parallel<T: Send>(n: usize, threads: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = threads.min(n).max(1);
    let pool = match pool() {
        Some(p) if threads > 1 => p,
        _ => return (0..n).map(f).collect(),
    };
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, T)>> = Mutex::new(Vec::with_capacity(n));
    let work = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        if i >= n {
            break;
        }
        let r = f(i);
        done.lock().unwrap_or_else(|e| e.into_inner()).push((i, r));
    };
    // The calling thread takes tasks too; a panic in a task is a bug, and the scope passes
    // it on to the caller.
    pool.in_place_scope(|s| {
        for _ in 1..threads {
            s.spawn(|_| work());
        }
        work();
    });
    let mut all = done.into_inner().unwrap_or_else(|e| e.into_inner());
    all.sort_unstable_by_key(|r| r.0);
    all.into_iter().map(|r| r.1).collect()
}

/// The cores this process may run on, in order (empty where unknown).
#[cfg(target_os = "linux")]
fn allowed_cores() -> Vec<usize> {
    // SAFETY: cpu_set_t is plain data; sched_getaffinity writes at most its size.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return Vec::new();
        }
        (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect()
    }
}

#[cfg(not(target_os = "linux"))]
fn allowed_cores() -> Vec<usize> {
    Vec::new()
}

/// The core the calling thread is on.
#[cfg(target_os = "linux")]
fn current_core() -> Option<usize> {
    // SAFETY: no arguments; returns −1 on failure.
    usize::try_from(unsafe { libc::sched_getcpu() }).ok()
}

#[cfg(not(target_os = "linux"))]
fn current_core() -> Option<usize> {
    None
}

/// Keeps the calling thread (a worker) on `core`. Pinned, because a worker left free is
/// pulled back beside the thread that wakes it (measured here: a task then took four times
/// as long, the two sharing one core); the calling thread itself is never pinned, so the
/// scheduler still places it and other processes as it sees fit. Best effort: a refusal
/// changes nothing.
#[cfg(target_os = "linux")]
fn place(core: usize) {
    // SAFETY: as above; the set names one core the process may already use.
    unsafe {
        let mut one: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(core, &mut one);
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &one);
    }
}

#[cfg(not(target_os = "linux"))]
fn place(_core: usize) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_order_on_any_number_of_threads() {
        for threads in [1, 2, 3, 8] {
            let got = parallel(37, threads, |i| i * i);
            assert_eq!(got, (0..37).map(|i| i * i).collect::<Vec<_>>());
        }
        assert!(parallel(0, 4, |i| i).is_empty());
    }
}
