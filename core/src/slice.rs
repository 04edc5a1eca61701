//! Slice helpers with no panicking path linked in.
//!
//! `core`'s `slice::reverse` splits the slice with `split_at_mut`, whose bounds assertion
//! survives optimisation at higher opt-levels and would put a panic path into the firmware.
//! These helpers use slice patterns only, so there is nothing to assert.

/// Reverses `s` in place.
pub(crate) fn reverse<T>(s: &mut [T]) {
    let mut rest = s;
    while let [first, middle @ .., last] = rest {
        core::mem::swap(first, last);
        rest = middle;
    }
}

#[cfg(test)]
mod tests {
    use super::reverse;

    #[test]
    fn reverses_even_odd_and_empty_slices() {
        for n in 0..6u8 {
            let mut v: heapless::Vec<u8, 8> = (0..n).collect();
            reverse(&mut v);
            let want: heapless::Vec<u8, 8> = (0..n).rev().collect();
            assert_eq!(v, want, "length {n}");
        }
    }
}
