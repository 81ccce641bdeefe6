//! The stack of media a ray is inside, for nested dielectrics (entering pushes, leaving removes).

/// How many media may be open (nested) at once; deeper nesting is counted in
/// [`TraceStats::media_overflows`](crate::trace::TraceStats::media_overflows) and ignored.
pub const MAX_NESTED_MEDIA: usize = 8;

/// Material indices of the media a ray is inside, innermost last.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct MediumStack {
    ids: [u32; MAX_NESTED_MEDIA],
    len: usize,
}

impl MediumStack {
    pub(crate) const EMPTY: MediumStack = MediumStack {
        ids: [0; MAX_NESTED_MEDIA],
        len: 0,
    };

    /// The innermost medium.
    #[inline]
    pub(crate) fn top(&self) -> Option<u32> {
        self.len
            .checked_sub(1)
            .and_then(|i| self.ids.get(i).copied())
    }

    /// Enters medium `id`; false when the stack is full.
    #[inline]
    pub(crate) fn push(&mut self, id: u32) -> bool {
        match self.ids.get_mut(self.len) {
            Some(slot) => {
                *slot = id;
                self.len += 1;
                true
            }
            None => false,
        }
    }

    /// Leaves medium `id`: removes its innermost occurrence (if any), keeping the order.
    #[inline]
    pub(crate) fn remove(&mut self, id: u32) {
        let live = self.ids.get(..self.len).unwrap_or(&[]);
        if let Some(pos) = live.iter().rposition(|&m| m == id) {
            if let Some(tail) = self.ids.get_mut(pos..self.len) {
                tail.rotate_left(1);
            }
            self.len -= 1;
        }
    }

    /// The open media, outermost first.
    #[inline]
    pub(crate) fn as_slice(&self) -> &[u32] {
        self.ids.get(..self.len).unwrap_or(&[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_media_enter_and_leave_in_any_order() {
        let mut s = MediumStack::EMPTY;
        assert_eq!(s.top(), None);
        assert!(s.push(3));
        assert!(s.push(5));
        assert_eq!(s.top(), Some(5));
        s.remove(3); // leave the outer medium first (overlapping volumes)
        assert_eq!(s.as_slice(), &[5]);
        s.remove(7); // not inside 7: nothing changes
        assert_eq!(s.as_slice(), &[5]);
        s.remove(5);
        assert_eq!(s.top(), None);
        for i in 0..MAX_NESTED_MEDIA as u32 {
            assert!(s.push(i));
        }
        assert!(!s.push(99));
    }
}
