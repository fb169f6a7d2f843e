//! Trials on several threads, results in trial order.
//!
//! Each thread keeps its own instances from trial to trial and takes the
//! next trial number from a shared counter; a thread does not run ahead of
//! the oldest unfinished trial by more than [`WINDOW`] trials, so the
//! results waiting to be handed on in order stay bounded. Threads the
//! system cannot start leave their trials to the others; if none starts,
//! the trials run on the calling thread.

use super::{Sweep, TrialResult};
use crate::master::Instances;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, PoisonError, mpsc};

/// Trials per thread that may finish before an older one is handed on.
const WINDOW: u64 = 64;

pub(super) fn run<E>(
    sweep: &Sweep,
    range: std::ops::Range<u64>,
    threads: usize,
    mut emit: impl FnMut(TrialResult) -> Result<(), E>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(), E> {
    let window = WINDOW * threads as u64;
    let next = AtomicU64::new(range.start);
    let stop = AtomicBool::new(false);
    // The first trial not yet handed on, and the threads waiting for it.
    let emitted = Mutex::new(range.start);
    let advanced = Condvar::new();
    let (send, receive) = mpsc::sync_channel::<TrialResult>(window as usize);
    std::thread::scope(|scope| {
        let mut started = 0;
        for _ in 0..threads {
            let send = send.clone();
            let (next, stop, emitted, advanced) = (&next, &stop, &emitted, &advanced);
            let worker = std::thread::Builder::new().spawn_scoped(scope, move || {
                let mut instances = Instances::new();
                loop {
                    let trial = next.fetch_add(1, Ordering::Relaxed);
                    if trial >= range.end {
                        break;
                    }
                    {
                        let mut first = emitted.lock().unwrap_or_else(PoisonError::into_inner);
                        while trial >= *first + window && !stop.load(Ordering::Relaxed) {
                            first = advanced.wait(first).unwrap_or_else(PoisonError::into_inner);
                        }
                    }
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let result = sweep.run_trial(trial, &mut instances);
                    progress(1);
                    if send.send(result).is_err() {
                        break;
                    }
                }
            });
            match worker {
                Ok(_) => started += 1,
                Err(_) => break,
            }
        }
        drop(send);
        if started == 0 {
            let mut instances = Instances::new();
            for trial in range {
                emit(sweep.run_trial(trial, &mut instances))?;
                progress(1);
            }
            return Ok(());
        }
        let mut waiting: BTreeMap<u64, TrialResult> = BTreeMap::new();
        let mut first = range.start;
        let mut outcome = Ok(());
        for result in receive.iter() {
            if outcome.is_err() {
                continue; // drained until every thread has stopped
            }
            waiting.insert(result.trial, result);
            while let Some(result) = waiting.remove(&first) {
                first += 1;
                if let Err(e) = emit(result) {
                    outcome = Err(e);
                    stop.store(true, Ordering::Relaxed);
                    break;
                }
            }
            *emitted.lock().unwrap_or_else(PoisonError::into_inner) = first;
            advanced.notify_all();
        }
        outcome
    })
}
