//! Many solves at once: scheduling tasks over a rayon pool, one task at a time per thread.

use std::sync::atomic::{AtomicUsize, Ordering};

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
        let pool = match threads {
            None => None,
            Some(0) => return Err(Error::invalid("threads", 0.0, "must be at least 1")),
            Some(n) => Some(thread_pool(n)?),
        };
        Ok(in_turns(tasks.len(), solve_one, pool.as_deref()))
    }
}

/// `solve_one(i)` for every `i < count`, in order of `i`, on every thread of `pool` (rayon's
/// global pool for `None`): each thread takes the next unsolved index until none is left. Solve
/// times differ by 10x and more between tasks (restarts), so rayon's halving split of a parallel
/// iterator can leave one thread idle while another works through a chunk of slow tasks; taking
/// one task at a time, the threads finish within one solve of each other.
pub(crate) fn in_turns<T: Send>(
    count: usize,
    solve_one: impl Fn(usize) -> T + Sync,
    pool: Option<&rayon::ThreadPool>,
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let take_turns = |_: rayon::BroadcastContext<'_>| {
        let mut solved = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= count {
                return solved;
            }
            solved.push((i, solve_one(i)));
        }
    };
    let per_thread = match pool {
        Some(pool) => pool.broadcast(take_turns),
        None => rayon::broadcast(take_turns),
    };
    let mut solved: Vec<(usize, T)> = per_thread.into_iter().flatten().collect();
    solved.sort_unstable_by_key(|(i, _)| *i);
    solved.into_iter().map(|(_, solution)| solution).collect()
}

/// A rayon pool of `n` threads, built once per `n` and kept: building one costs about 90 µs, a
/// noticeable share of a small batch.
pub(crate) fn thread_pool(n: usize) -> Result<std::sync::Arc<rayon::ThreadPool>> {
    use std::sync::{Arc, Mutex, OnceLock};
    /// The pools built so far, by thread count.
    type Pools = Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>>;
    static POOLS: OnceLock<Pools> = OnceLock::new();
    let mut pools = POOLS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some((_, pool)) = pools.iter().find(|(threads, _)| *threads == n) {
        return Ok(Arc::clone(pool));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| {
            Error::invalid(
                "threads",
                n as f64,
                format!("must be a pool rayon can build: {e}"),
            )
        })?;
    let pool = Arc::new(pool);
    pools.push((n, Arc::clone(&pool)));
    Ok(pool)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every index is solved exactly once and the results come back in index order, for batches
    /// smaller than, equal to and much larger than the pool.
    #[test]
    fn in_turns_solves_each_index_once_and_keeps_the_order() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for count in [0, 1, 2, 3, 500] {
                let calls: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
                let squares = in_turns(
                    count,
                    |i| {
                        calls[i].fetch_add(1, Ordering::Relaxed);
                        i * i
                    },
                    Some(&pool),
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
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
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
            Some(&pool),
        );
        assert!(others_finished_first[0], "tasks waited behind task 0");
    }
}
