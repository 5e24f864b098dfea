//! The declared draws' lists, kept from one frame's graph to the next: a
//! graph is declared anew each frame, and a pass of 10,000 draws would
//! otherwise grow its list from nothing (14 reallocations, each moving
//! every draw so far) and give it back to the allocator at the frame's end.
//! The runner hands each frame's emptied lists back; the next graph's
//! passes take them, in declaration order, on the calling thread.

use std::cell::RefCell;

use crate::graph::declare::draw::Draw;

/// Lists kept at most (each pass with draws takes one).
const MAX_SPARE: usize = 16;

/// Bytes of capacity kept at most over all lists: a frame of 100,000
/// draws keeps its list; a one-off larger frame gives its back.
const MAX_SPARE_BYTES: usize = 256 << 20;

thread_local! {
    /// Emptied lists, the first pass's last (taken with `pop`).
    static SPARE: RefCell<Vec<Vec<Draw<'static>>>> = const { RefCell::new(Vec::new()) };
}

/// `list` (empty) as a list of draws of any lifetime.
fn relabel<'b>(list: Vec<Draw<'_>>) -> Vec<Draw<'b>> {
    debug_assert!(list.is_empty());
    let mut list = std::mem::ManuallyDrop::new(list);
    let (ptr, cap) = (list.as_mut_ptr(), list.capacity());
    // SAFETY: `Draw<'x>` and `Draw<'y>` differ only in a lifetime, so they
    // have one size and alignment and the allocation fits either; the list
    // is empty, so no draw of the old lifetime is reachable through the new
    // one, and `ManuallyDrop` keeps the old list from freeing the
    // allocation the new one now owns.
    unsafe { Vec::from_raw_parts(ptr.cast::<Draw<'b>>(), 0, cap) }
}

/// A list for a pass's first draw: last frame's, if one is kept.
pub(crate) fn take<'a>() -> Vec<Draw<'a>> {
    SPARE
        .with(|s| s.borrow_mut().pop())
        .map(relabel)
        .unwrap_or_default()
}

/// A frame's lists, emptied (their draws dropped) and kept for the next
/// frame's passes, in pass order.
pub(crate) fn give_back(lists: Vec<Vec<Draw<'_>>>) {
    let size = std::mem::size_of::<Draw<'static>>().max(1);
    SPARE.with(|s| {
        let Ok(mut spare) = s.try_borrow_mut() else {
            return;
        };
        let mut bytes: usize = spare.iter().map(|l| l.capacity() * size).sum();
        // The first pass's list is pushed last, so the next frame's first
        // pass pops it.
        for mut list in lists.into_iter().rev() {
            if list.capacity() == 0 || spare.len() >= MAX_SPARE {
                continue;
            }
            let grown = bytes.saturating_add(list.capacity() * size);
            if grown > MAX_SPARE_BYTES {
                continue;
            }
            list.clear();
            bytes = grown;
            spare.push(relabel(list));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_list_given_back_is_taken_again_with_its_capacity_and_empty() {
        // Nothing kept on this thread yet.
        assert_eq!(take().capacity(), 0);
        let mut first: Vec<Draw<'_>> = Vec::with_capacity(300);
        let second: Vec<Draw<'_>> = Vec::with_capacity(7);
        let (a, b) = (first.as_mut_ptr(), second.as_ptr());
        give_back(vec![first, second, Vec::new()]);
        let again: Vec<Draw<'_>> = take();
        assert_eq!((again.as_ptr(), again.len()), (a as *const _, 0));
        assert!(again.capacity() >= 300);
        let next: Vec<Draw<'_>> = take();
        assert_eq!(next.as_ptr(), b);
        assert_eq!(take().capacity(), 0, "an empty list is not kept");
    }

    #[test]
    fn lists_past_the_limits_are_freed() {
        let size = std::mem::size_of::<Draw<'static>>();
        let huge: Vec<Draw<'_>> = Vec::with_capacity(MAX_SPARE_BYTES / size + 1);
        give_back(vec![huge]);
        assert_eq!(take().capacity(), 0);
        give_back((0..MAX_SPARE + 4).map(|_| Vec::with_capacity(1)).collect());
        let mut kept = 0;
        while take().capacity() > 0 {
            kept += 1;
        }
        assert_eq!(kept, MAX_SPARE);
    }
}
