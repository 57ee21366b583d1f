//! A recorder's writer thread: the simulation thread copies each sample's numbers into a
//! batch and hands full batches over; the thread formats them, writes the file and hands the
//! emptied batches back for reuse (a ROS bag recorder's arrangement).
//!
//! Why: formatting numbers (JSON for MCAP, shortest round-trip decimals for CSV), compressing
//! and writing are most of a logged run's extra cost, and none of it needs to hold up the next
//! step. Batches keep the hand-overs (and their wake-ups) rare, and recycling them keeps steady
//! logging free of allocation on the simulation thread.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, sync_channel, Receiver, Sender, SyncSender};
use std::thread::JoinHandle;

use crate::IoError;

/// Batches that may wait for the writer thread before the simulation waits for it.
const QUEUED_JOBS: usize = 16;

/// The simulation thread's end of a writer thread that takes jobs `J` and returns emptied
/// batches `B`.
pub(crate) struct WriterThread<J, B> {
    path: PathBuf,
    /// None once the thread has stopped (on a write error, which `finish` returns).
    jobs: Option<SyncSender<J>>,
    /// Batches the thread has finished with.
    free: Receiver<B>,
    thread: Option<JoinHandle<Result<(), IoError>>>,
}

impl<J: Send + 'static, B: Default + Send + 'static> WriterThread<J, B> {
    /// Starts the thread `name`, which runs `write` over the jobs in order (returning emptied
    /// batches through its `Sender`) and stops at its first error; `path` names the file in
    /// the error if the thread cannot start or panics.
    pub(crate) fn spawn<F>(name: &str, path: &Path, write: F) -> Result<Self, IoError>
    where
        F: FnOnce(Receiver<J>, Sender<B>) -> Result<(), IoError> + Send + 'static,
    {
        let (jobs, queue) = sync_channel(QUEUED_JOBS);
        let (done, free) = mpsc::channel();
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || write(queue, done))
            .map_err(|error| IoError::File {
                path: path.display().to_string(),
                error,
            })?;
        Ok(Self {
            path: path.to_path_buf(),
            jobs: Some(jobs),
            free,
            thread: Some(thread),
        })
    }

    /// Hands `job` to the thread; once it has stopped, nothing more is sent.
    pub(crate) fn send(&mut self, job: J) {
        if let Some(jobs) = &self.jobs {
            if jobs.send(job).is_err() {
                self.jobs = None;
            }
        }
    }

    /// Whether the thread still takes jobs.
    pub(crate) fn is_open(&self) -> bool {
        self.jobs.is_some()
    }

    /// An emptied batch back from the thread, or a new one.
    pub(crate) fn recycled(&self) -> B {
        self.free.try_recv().unwrap_or_default()
    }

    /// Hangs up (the thread writes what it holds and closes its file), waits for it and
    /// returns its result.
    pub(crate) fn finish(&mut self) -> Result<(), IoError> {
        self.jobs = None;
        match self.thread.take().map(JoinHandle::join) {
            None | Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(e))) => Err(e),
            // Not `IoError::Log`, which names an MCAP writer's error: the CSV has a thread too.
            Some(Err(_)) => Err(IoError::File {
                path: self.path.display().to_string(),
                error: std::io::Error::other("the file's writer thread panicked"),
            }),
        }
    }
}
