//! The space of sign assignments: which components of the printed points get a sign,
//! and the mapping between a candidate's code (an integer) and its signs.
//!
//! Varying: every component (x, y and z) of the six base points `a_i` and the six
//! platform points `b_i` whose printed magnitude is not zero (a zero has no sign). The z
//! components vary too because with them fixed as printed no sign assignment meets the
//! chapter's statements (see `docs/reproduction.md`). The varying components are listed
//! in the order `a_1.x, a_1.y, a_1.z, a_2.x, …, a_6.z, b_1.x, …, b_6.z` (zeros left
//! out); slot `k` of
//! that list is bit `n − 1 − k` of the code (`n` slots), and a set bit means "negative".
//! So code 0 is the geometry as printed, and ordering codes numerically orders the sign
//! strings (`+` before `−`, first slot first) lexicographically.

use std::fmt;

/// Which point set a component belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PointSet {
    /// Base joint centres `a_i`, N frame.
    Base,
    /// Platform joint centres `b_i`, B frame.
    Platform,
}

/// One component that receives a sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Slot {
    /// Base or platform.
    pub(crate) set: PointSet,
    /// Leg index, 0-based.
    pub(crate) leg: usize,
    /// Component: 0 = x, 1 = y, 2 = z.
    pub(crate) axis: usize,
}

impl fmt::Display for Slot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let set = match self.set {
            PointSet::Base => 'a',
            PointSet::Platform => 'b',
        };
        let axis = ['x', 'y', 'z'][self.axis];
        write!(f, "{set}{}.{axis}", self.leg + 1)
    }
}

/// Six points `[x, y, z]`.
pub(crate) type Points = [[f64; 3]; 6];

/// The printed magnitudes and the list of components that receive a sign.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SignSpace {
    base: Points,
    platform: Points,
    slots: Vec<Slot>,
}

impl SignSpace {
    /// The space of the printed points, every component taken as a magnitude (its
    /// absolute value).
    pub(crate) fn new(base: &Points, platform: &Points) -> Self {
        let magnitudes = |pts: &Points| pts.map(|p| p.map(f64::abs));
        let (base, platform) = (magnitudes(base), magnitudes(platform));
        let mut slots = Vec::new();
        for (set, pts) in [(PointSet::Base, &base), (PointSet::Platform, &platform)] {
            for leg in 0..6 {
                for axis in 0..3 {
                    if pts[leg][axis] != 0.0 {
                        slots.push(Slot { set, leg, axis });
                    }
                }
            }
        }
        Self {
            base,
            platform,
            slots,
        }
    }

    /// The components that receive a sign, in slot order.
    pub(crate) fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// The code bits of the z components: `code & z_mask() == 0` means every z as printed.
    pub(crate) fn z_mask(&self) -> u32 {
        (0..self.slots.len())
            .filter(|&k| self.slots[k].axis == 2)
            .fold(0, |m, k| m | self.bit(k))
    }

    /// Number of candidates, `2^n`.
    pub(crate) fn count(&self) -> u64 {
        1u64 << self.slots.len()
    }

    /// Bit of the code that holds slot `k`'s sign.
    fn bit(&self, k: usize) -> u32 {
        1 << (self.slots.len() - 1 - k)
    }

    /// Signs (`true` = negative) of every slot for `code`, in slot order.
    pub(crate) fn negatives(&self, code: u32) -> Vec<bool> {
        (0..self.slots.len())
            .map(|k| code & self.bit(k) != 0)
            .collect()
    }

    /// The sign string of `code`, one `+` or `-` per slot.
    pub(crate) fn sign_string(&self, code: u32) -> String {
        self.negatives(code)
            .iter()
            .map(|&n| if n { '-' } else { '+' })
            .collect()
    }

    /// Base and platform points of candidate `code`.
    pub(crate) fn apply(&self, code: u32) -> (Points, Points) {
        let (mut base, mut platform) = (self.base, self.platform);
        for (k, slot) in self.slots.iter().enumerate() {
            if code & self.bit(k) != 0 {
                let pts = match slot.set {
                    PointSet::Base => &mut base,
                    PointSet::Platform => &mut platform,
                };
                pts[slot.leg][slot.axis] = -pts[slot.leg][slot.axis];
            }
        }
        (base, platform)
    }

    /// The code of signed points, or `None` if they are not a sign assignment of this
    /// space's magnitudes (a magnitude differs, or a zero got a sign).
    pub(crate) fn encode(&self, base: &Points, platform: &Points) -> Option<u32> {
        let (b0, p0) = self.apply(0);
        let same_magnitudes = |got: &Points, want: &Points| {
            (0..6).all(|i| {
                (0..3).all(|c| {
                    got[i][c].abs() == want[i][c]
                        && !(want[i][c] == 0.0 && got[i][c].is_sign_negative())
                })
            })
        };
        if !(same_magnitudes(base, &b0) && same_magnitudes(platform, &p0)) {
            return None;
        }
        let mut code = 0;
        for (k, slot) in self.slots.iter().enumerate() {
            let pts = match slot.set {
                PointSet::Base => base,
                PointSet::Platform => platform,
            };
            if pts[slot.leg][slot.axis] < 0.0 {
                code |= self.bit(k);
            }
        }
        Some(code)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn printed() -> (Points, Points) {
        let base = [
            [0.6, 0.2, 0.0],
            [0.1, 0.5, 0.1],
            [0.3, 0.3, 0.0],
            [0.3, 0.4, 0.0],
            [0.2, 0.3, 0.05],
            [0.5, 0.2, 0.0],
        ];
        let platform = [
            [0.3, 0.0, 0.1],
            [0.3, 0.2, 0.0],
            [0.0, 0.3, 0.0],
            [0.2, 0.1, 0.1],
            [0.15, 0.2, 0.05],
            [0.15, 0.15, 0.05],
        ];
        (base, platform)
    }

    #[test]
    fn zero_components_get_no_sign() {
        let (a, b) = printed();
        let space = SignSpace::new(&a, &b);
        // 36 components, of which 8 are printed as 0.0.
        assert_eq!(space.slots().len(), 28);
        assert_eq!(space.count(), 1 << 28);
        let names: Vec<String> = space.slots().iter().map(Slot::to_string).collect();
        assert_eq!(names[0], "a1.x");
        assert_eq!(names[2], "a2.x");
        assert_eq!(names[4], "a2.z");
        assert_eq!(names[13], "a6.y");
        // b1.y and b3.x are printed as 0.0: left out, and so are the zero z components.
        assert_eq!(names[14], "b1.x");
        assert_eq!(names[15], "b1.z");
        assert_eq!(names[16], "b2.x");
        for zero in ["b1.y", "b3.x", "a1.z", "a3.z", "b2.z", "b3.z"] {
            assert!(!names.contains(&zero.to_string()), "{zero}");
        }
        assert_eq!(names[27], "b6.z");
        // Six non-zero z components: a2, a5, b1, b4, b5, b6.
        assert_eq!(space.z_mask().count_ones(), 6);
        assert_eq!(space.z_mask() & 1, 1);
        assert_eq!(space.z_mask() & (1 << 27), 0);
    }

    #[test]
    fn code_zero_is_as_printed_and_msb_is_the_first_slot() {
        let (a, b) = printed();
        let space = SignSpace::new(&a, &b);
        assert_eq!(space.apply(0), (a, b));
        let (a1, b1) = space.apply(1 << 27);
        assert_eq!(a1[0], [-0.6, 0.2, 0.0]);
        assert_eq!(b1, b);
        let (a2, b2) = space.apply(1);
        assert_eq!(a2, a);
        assert_eq!(b2[5], [0.15, 0.15, -0.05]);
        // Slots 0..=13 are a1.x a1.y a2.x a2.y a2.z a3.x a3.y a4.x a4.y a5.x a5.y a5.z
        // a6.x a6.y; then b1.x b1.z, so slot 16 is b2.x: bit 28 - 1 - 16 = 11.
        let (_, b3) = space.apply(1 << 11);
        assert_eq!(b3[1], [-0.3, 0.2, 0.0]);
        assert_eq!(
            space.sign_string(1 << 11),
            format!("{}-{}", "+".repeat(16), "+".repeat(11))
        );
    }

    #[test]
    fn encode_inverts_apply_and_rejects_foreign_points() {
        let (a, b) = printed();
        let space = SignSpace::new(&a, &b);
        for code in [
            0u32,
            1,
            0b1011_0110_0101,
            (1 << 28) - 1,
            0xAAA_AAAA,
            0x555_5555,
        ] {
            let (pa, pb) = space.apply(code);
            assert_eq!(space.encode(&pa, &pb), Some(code));
            // Zero components stay exactly +0.0; magnitudes are kept.
            assert!(!pb[0][1].is_sign_negative() && !pb[2][0].is_sign_negative());
            assert!(!pa[0][2].is_sign_negative());
            assert_eq!(pa[1][2].abs(), 0.1);
        }
        let (mut pa, pb) = space.apply(5);
        pa[4][2] = 0.06;
        assert_eq!(space.encode(&pa, &pb), None);
        let (pa, mut pb) = space.apply(5);
        pb[0][1] = -0.0;
        assert_eq!(space.encode(&pa, &pb), None);
        let (mut pa, pb) = space.apply(5);
        pa[0][0] = 0.61;
        assert_eq!(space.encode(&pa, &pb), None);
    }

    #[test]
    fn lexicographic_order_is_numeric_order() {
        let (a, b) = printed();
        let space = SignSpace::new(&a, &b);
        let codes = [3u32, 1 << 21, 77, 1 << 20, 0, 4096];
        let mut by_code = codes.to_vec();
        by_code.sort();
        let mut by_string = codes.to_vec();
        // '+' (0x2B) sorts before '-' (0x2D) in ASCII.
        by_string.sort_by_key(|&c| space.sign_string(c));
        assert_eq!(by_code, by_string);
    }
}
