//! Walls: straight segments (and the axis-aligned box made of four of them), with the same
//! contact law as grain–grain contacts (m* = m, the wall immovable).

use glam::DVec2;

/// A wall. Both faces are active; a segment's ends are rounded (the nearest point is used).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub enum Wall {
    /// The segment from `a` to `b` (m).
    Segment {
        /// One end (m).
        a: DVec2,
        /// The other end (m).
        b: DVec2,
    },
}

impl Wall {
    /// The four walls of the box [min, max] (m), counter-clockwise from the bottom.
    pub fn axis_aligned_box(min: DVec2, max: DVec2) -> [Wall; 4] {
        let c = [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)];
        [0, 1, 2, 3].map(|k| Wall::Segment {
            a: c[k],
            b: c[(k + 1) % 4],
        })
    }

    /// The point of the wall nearest to `p` (m).
    #[inline]
    pub fn nearest_point(&self, p: DVec2) -> DVec2 {
        match *self {
            Wall::Segment { a, b } => {
                let ab = b - a;
                let len2 = ab.length_squared();
                let s = if len2 > 0.0 {
                    ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                a + s * ab
            }
        }
    }

    /// Lower-left and upper-right corners of the wall's bounding box (m).
    pub fn bounds(&self) -> (DVec2, DVec2) {
        match *self {
            Wall::Segment { a, b } => (a.min(b), a.max(b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_point_clamps_to_ends() {
        let w = Wall::Segment {
            a: DVec2::ZERO,
            b: DVec2::X,
        };
        assert_eq!(w.nearest_point(DVec2::new(0.5, 2.0)), DVec2::new(0.5, 0.0));
        assert_eq!(w.nearest_point(DVec2::new(2.0, 1.0)), DVec2::X);
    }
}
