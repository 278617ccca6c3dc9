//! The live FMU states of this binary: what an `fmi2FMUstate` handle points to.
//!
//! A handle is the address of a boxed serialized state, but it is never dereferenced on the
//! importer's word: every handle an importer passes back is looked up here first, so a stale,
//! freed or made-up handle is an error with a message instead of undefined behaviour. Each state
//! belongs to the instance that made it and is freed with it (`fmi2FreeInstance`) if the
//! importer did not free it. States are not on the stepping path, so one lock is cheap enough.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Identifies an instance as the owner of its states.
pub type Owner = u64;

static NEXT_OWNER: AtomicU64 = AtomicU64::new(1);

/// A new owner id; ids are never reused within a process.
pub fn new_owner() -> Owner {
    NEXT_OWNER.fetch_add(1, Ordering::Relaxed)
}

struct Entry {
    owner: Owner,
    /// Boxed so the handle (the box's address) survives moves of the entry and a rewrite of
    /// the bytes by `fmi2GetFMUstate` with a reused handle.
    #[allow(clippy::box_collection)]
    bytes: Box<Vec<u8>>,
}

impl Entry {
    fn handle(&self) -> usize {
        // The box's address: stable while the entry lives, distinct between live entries.
        std::ptr::from_ref::<Vec<u8>>(&self.bytes).addr()
    }
}

static LIVE: Mutex<Vec<Entry>> = Mutex::new(Vec::new());

fn live() -> MutexGuard<'static, Vec<Entry>> {
    // A panic while holding the lock cannot leave the vector inconsistent (every update is
    // one push, swap_remove or assignment), so a poisoned lock is still usable.
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

const UNKNOWN: &str = "FMUstate is not a live FMU state of this FMU (freed already, or never returned by fmi2GetFMUstate / fmi2DeSerializeFMUstate)";

/// Stores a new state for `owner` and returns its handle.
pub fn insert(owner: Owner, bytes: Vec<u8>) -> usize {
    let entry = Entry { owner, bytes: Box::new(bytes) };
    let handle = entry.handle();
    live().push(entry);
    handle
}

/// Overwrites the live state `handle` (`fmi2GetFMUstate` with a non-NULL `*FMUstate`).
pub fn replace(handle: usize, bytes: Vec<u8>) -> Result<(), String> {
    let mut live = live();
    let entry = live.iter_mut().find(|e| e.handle() == handle).ok_or(UNKNOWN)?;
    *entry.bytes = bytes;
    Ok(())
}

/// Runs `f` on the bytes of live state `handle`.
pub fn with<R>(handle: usize, f: impl FnOnce(&[u8]) -> R) -> Result<R, String> {
    let live = live();
    let entry = live.iter().find(|e| e.handle() == handle).ok_or(UNKNOWN)?;
    Ok(f(&entry.bytes))
}

/// Frees live state `handle`.
pub fn remove(handle: usize) -> Result<(), String> {
    let mut live = live();
    let index = live.iter().position(|e| e.handle() == handle).ok_or(UNKNOWN)?;
    let entry = live.swap_remove(index);
    drop(live);
    drop(entry);
    Ok(())
}

/// Frees every state `owner` still holds (its instance is being freed).
pub fn remove_all_of(owner: Owner) {
    let removed: Vec<Entry> = {
        let mut live = live();
        let (gone, kept): (Vec<Entry>, Vec<Entry>) = live.drain(..).partition(|e| e.owner == owner);
        *live = kept;
        gone
    };
    drop(removed);
}

/// How many states are alive in this process (for leak tests).
pub fn live_count() -> usize {
    live().len()
}

/// How many states `owner` holds.
#[cfg(test)]
pub fn count_of(owner: Owner) -> usize {
    live().iter().filter(|e| e.owner == owner).count()
}
