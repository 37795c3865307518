//! Many solves at once: scheduling tasks over a rayon pool, one task at a time per thread.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use nalgebra::DVector;

use super::{Solution, Solver};
use crate::error::{Error, Result};
use crate::task::Task;

impl Solver<'_> {
    /// Solves many tasks in parallel (rayon), one start configuration each (`starts` of length 1
    /// is shared by all). Each solve is exactly [`Solver::solve`], so the results do not depend on
    /// the thread count. Each thread takes the next unsolved task until none is left, so a batch
    /// whose solve times differ widely still keeps every thread busy to the end. `threads`: `None` for rayon's global pool (one thread per core),
    /// `Some(n)` for a pool of n threads. `progress` counts finished solves as they finish.
    ///
    /// # Errors
    /// [`Error::Shape`] when `starts` is neither 1 nor `tasks.len()` long, [`Error::InvalidValue`]
    /// for `threads == Some(0)`; per task, the errors of [`Solver::solve`].
    pub fn solve_many(
        &self,
        tasks: &[Task],
        starts: &[DVector<f64>],
        threads: Option<usize>,
        progress: Option<&AtomicUsize>,
    ) -> Result<Vec<Result<Solution>>> {
        if starts.len() != 1 && starts.len() != tasks.len() {
            return Err(Error::shape(
                "starts",
                format!("1 or {} start configurations", tasks.len()),
                starts.len(),
            ));
        }
        let solve_one = |i: usize| {
            if self.interrupt.is_some_and(|stop| stop.interrupted()) {
                return Err(Error::Interrupted);
            }
            let start = &starts[if starts.len() == 1 { 0 } else { i }];
            let solution = self.solve(&tasks[i], start.as_slice());
            if let Some(counter) = progress {
                counter.fetch_add(1, Ordering::Relaxed);
            }
            solution
        };
        let workers = threads.map(Workers::new).transpose()?;
        Ok(in_turns(tasks.len(), solve_one, workers.as_ref()))
    }
}

/// `solve_one(i)` for every `i < count`, in order of `i`, by the `workers` (every thread of
/// rayon's global pool for `None`): each worker takes the next unsolved index until none is left.
/// Solve times differ by 10x and more between tasks (restarts), so rayon's halving split of a
/// parallel iterator can leave one thread idle while another works through a chunk of slow tasks;
/// taking one task at a time, the workers finish within one solve of each other.
pub(crate) fn in_turns<T: Send>(
    count: usize,
    solve_one: impl Fn(usize) -> T + Sync,
    workers: Option<&Workers>,
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let take_turns = || {
        let mut solved = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= count {
                return solved;
            }
            solved.push((i, solve_one(i)));
        }
    };
    let mut solved: Vec<(usize, T)> = match workers {
        Some(workers) => {
            let done = Mutex::new(Vec::new());
            workers.pool.scope(|scope| {
                for _ in 0..workers.count {
                    scope.spawn(|_| {
                        let mine = take_turns();
                        done.lock().unwrap_or_else(|e| e.into_inner()).extend(mine);
                    });
                }
            });
            done.into_inner().unwrap_or_else(|e| e.into_inner())
        }
        None => rayon::broadcast(|_| take_turns()).into_iter().flatten().collect(),
    };
    solved.sort_unstable_by_key(|(i, _)| *i);
    solved.into_iter().map(|(_, solution)| solution).collect()
}

/// `count` workers for [`in_turns`], on the one pool the batches of the process share.
pub(crate) struct Workers {
    pool: Arc<rayon::ThreadPool>,
    count: usize,
}

impl Workers {
    /// `n` workers. The pool is built once, with as many threads as the largest `n` asked for so
    /// far (building one costs about 90 µs, a noticeable share of a small batch), and replaced by
    /// a larger one when more are asked for: a process keeps one pool whatever the requests.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for `n == 0` or a pool rayon cannot build.
    pub(crate) fn new(n: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::invalid("threads", 0.0, "must be at least 1"));
        }
        static POOL: Mutex<Option<Arc<rayon::ThreadPool>>> = Mutex::new(None);
        let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(existing) = pool.as_ref().filter(|p| p.current_num_threads() >= n) {
            return Ok(Workers {
                pool: Arc::clone(existing),
                count: n,
            });
        }
        let built = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| {
                Error::invalid(
                    "threads",
                    n as f64,
                    format!("must be a pool rayon can build: {e}"),
                )
            })?;
        let built = Arc::new(built);
        *pool = Some(Arc::clone(&built));
        Ok(Workers {
            pool: built,
            count: n,
        })
    }

    /// How many workers solve at once.
    pub(crate) fn count(&self) -> usize {
        self.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every index is solved exactly once and the results come back in index order, for batches
    /// smaller than, equal to and much larger than the pool.
    #[test]
    fn in_turns_solves_each_index_once_and_keeps_the_order() {
        for threads in [1, 2, 3] {
            let workers = Workers::new(threads).unwrap();
            for count in [0, 1, 2, 3, 500] {
                let calls: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
                let squares = in_turns(
                    count,
                    |i| {
                        calls[i].fetch_add(1, Ordering::Relaxed);
                        i * i
                    },
                    Some(&workers),
                );
                assert_eq!(squares, (0..count).map(|i| i * i).collect::<Vec<_>>());
                assert!(calls.iter().all(|c| c.load(Ordering::Relaxed) == 1));
            }
        }
        assert_eq!(in_turns(4, |i| i + 1, None), vec![1, 2, 3, 4]);
    }

    /// No task waits behind a slow one while a thread is free: task 0 does not finish until
    /// every other task has (or 10 s have passed), so the other tasks must all be taken by the
    /// pool's other thread. A scheduler that hands each thread a chunk of tasks up front would
    /// leave task 0's chunk-mates waiting behind it.
    #[test]
    fn in_turns_never_queues_a_task_behind_a_slow_one() {
        let workers = Workers::new(2).unwrap();
        let count = 64;
        let finished = AtomicUsize::new(0);
        let others_finished_first = in_turns(
            count,
            |i| {
                if i > 0 {
                    finished.fetch_add(1, Ordering::SeqCst);
                    return true;
                }
                let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
                while finished.load(Ordering::SeqCst) < count - 1 && std::time::Instant::now() < deadline {
                    std::thread::yield_now();
                }
                finished.load(Ordering::SeqCst) == count - 1
            },
            Some(&workers),
        );
        assert!(others_finished_first[0], "tasks waited behind task 0");
    }

    /// Batches asking for 1 to 6 threads leave one pool of 6: a request for fewer threads than
    /// the pool has shares it (and runs that many workers), a larger one replaces it.
    #[test]
    fn one_pool_serves_every_thread_count() {
        let mut last = None;
        for n in 1..=6 {
            let workers = Workers::new(n).unwrap();
            assert!(workers.pool.current_num_threads() >= n);
            assert_eq!(workers.count(), n);
            last = Some(workers);
        }
        let six = last.unwrap();
        for n in 1..=6 {
            assert!(Arc::ptr_eq(&Workers::new(n).unwrap().pool, &six.pool), "n = {n}");
        }
        // Two workers on the pool of six: at most two solves at once.
        let running = AtomicUsize::new(0);
        let most = AtomicUsize::new(0);
        let two = Workers::new(2).unwrap();
        in_turns(
            40,
            |_| {
                let now = running.fetch_add(1, Ordering::SeqCst) + 1;
                most.fetch_max(now, Ordering::SeqCst);
                std::thread::sleep(std::time::Duration::from_millis(2));
                running.fetch_sub(1, Ordering::SeqCst);
            },
            Some(&two),
        );
        assert!(most.load(Ordering::SeqCst) <= 2);
        assert!(Workers::new(0).is_err());
    }
}
