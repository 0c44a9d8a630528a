//! Step 2b: classification of front nodes by interior angle (§3.1.1, Figure 2) and of front
//! edges by state (Q-Morph's 1-1 / 1-0 / 0-1 / 0-0, Figure 1).

use crate::front::{EntryId, Front};
use crate::geom::{interior_angle, Point};
use crate::mesh::Mesh;

/// Node classes of the paper (angle thresholds in degrees).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum NodeClass {
    /// α ≤ 135°: the element closes the corner, no new node.
    End,
    /// 135° < α ≤ 225°: one new node on the bisector.
    Side,
    /// 225° < α ≤ 315°: the corner is turned with three elements.
    Corner,
    /// α > 315°: the front reverses; turned with four elements.
    Reversal,
}

pub const END_MAX_DEG: f64 = 135.0;
pub const SIDE_MAX_DEG: f64 = 225.0;
pub const CORNER_MAX_DEG: f64 = 315.0;

impl NodeClass {
    pub fn of_angle(alpha: f64) -> NodeClass {
        let d = alpha.to_degrees();
        if d <= END_MAX_DEG {
            NodeClass::End
        } else if d <= SIDE_MAX_DEG {
            NodeClass::Side
        } else if d <= CORNER_MAX_DEG {
            NodeClass::Corner
        } else {
            NodeClass::Reversal
        }
    }

    /// The class of the interior angle at `b` of `a → b → c` (region on the left), without
    /// a trigonometric call: the angle is placed against the thresholds by the signs of
    /// `sin α ± cos α` (`α` = 135°, 225°, 315° are where `sin α = ∓cos α`). Within a relative
    /// margin of a threshold or of 0°/360° the result is taken from [`NodeClass::of_angle`]
    /// of [`interior_angle`], so this always agrees with `of_angle(interior_angle(a, b, c))`.
    #[inline]
    pub fn at(a: Point, b: Point, c: Point) -> NodeClass {
        let u = a - b;
        let v = c - b;
        // Unnormalised sin and cos of the angle from (c - b) counter-clockwise to (a - b),
        // exactly as `interior_angle` computes them.
        let s = v.cross(u);
        let co = v.dot(u);
        let margin = 1e-9 * (s.abs() + co.abs());
        let (plus, minus) = (co + s, co - s);
        if !(plus.abs() > margin && minus.abs() > margin) {
            // Near a threshold, degenerate (a or c on b) or NaN.
            return NodeClass::of_angle(interior_angle(a, b, c));
        }
        // On or near the cos axis the signs decide alone, as in `interior_angle`: sin ≤ 0
        // (also −0) with cos > 0 is 360° (Reversal), sin > 0 is a small angle (End), and
        // around 180° it is Side either way.
        if s > 0.0 {
            // α in (0°, 180°): ≤ 135° while cos α > −sin α.
            if plus > 0.0 {
                NodeClass::End
            } else {
                NodeClass::Side
            }
        } else if minus < 0.0 {
            // α in (180°, 225°): cos α < sin α.
            NodeClass::Side
        } else if plus < 0.0 {
            // α in (225°, 315°).
            NodeClass::Corner
        } else {
            NodeClass::Reversal
        }
    }

    /// The class of front entry `e` (its node with the previous and next front nodes); equal
    /// to `NodeClass::of_angle(front.angle(mesh, e))`, several times cheaper.
    #[inline]
    pub fn of_entry(front: &Front, mesh: &Mesh, e: EntryId) -> NodeClass {
        NodeClass::at(
            mesh.pos(front.node(front.prev(e))),
            mesh.pos(front.node(e)),
            mesh.pos(front.node(front.next(e))),
        )
    }

    /// Number of elements this node's angle is divided into when it is turned.
    pub fn divisions(self) -> u32 {
        match self {
            NodeClass::End => 1,
            NodeClass::Side => 2,
            NodeClass::Corner => 3,
            NodeClass::Reversal => 4,
        }
    }
}

/// State of one end of a front edge: `Closed` (1) when its angle is small enough for the
/// neighbouring front edge to serve as the element's side, `Open` (0) when a new side edge
/// must be made.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum EndState {
    Closed,
    Open,
}

impl EndState {
    pub fn of_angle(alpha: f64) -> EndState {
        if NodeClass::of_angle(alpha) == NodeClass::End {
            EndState::Closed
        } else {
            EndState::Open
        }
    }
}

/// State of a front edge: (left end, right end).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct EdgeState {
    pub left: EndState,
    pub right: EndState,
}

impl EdgeState {
    /// The state of edge `e` from the end-node classes the front keeps ([`Front::is_end`]).
    pub fn of(front: &Front, mesh: &Mesh, e: EntryId) -> EdgeState {
        let end = |x: EntryId| {
            if front.is_end(mesh, x) {
                EndState::Closed
            } else {
                EndState::Open
            }
        };
        EdgeState {
            left: end(e),
            right: end(front.next(e)),
        }
    }

    /// Paving order of the states: 1-1 first (closes a corner), then 1-0 / 0-1 (continues a
    /// row), then 0-0 (starts a row).
    pub fn rank(self) -> u8 {
        match (self.left, self.right) {
            (EndState::Closed, EndState::Closed) => 0,
            (EndState::Closed, EndState::Open) | (EndState::Open, EndState::Closed) => 1,
            (EndState::Open, EndState::Open) => 2,
        }
    }
}

impl std::fmt::Display for EdgeState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let b = |s: EndState| if s == EndState::Closed { 1 } else { 0 };
        write!(f, "{}-{}", b(self.left), b(self.right))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_follow_the_paper() {
        let r = |d: f64| d.to_radians();
        assert_eq!(NodeClass::of_angle(r(90.0)), NodeClass::End);
        assert_eq!(NodeClass::of_angle(r(135.0)), NodeClass::End);
        assert_eq!(NodeClass::of_angle(r(136.0)), NodeClass::Side);
        assert_eq!(NodeClass::of_angle(r(225.0)), NodeClass::Side);
        assert_eq!(NodeClass::of_angle(r(270.0)), NodeClass::Corner);
        assert_eq!(NodeClass::of_angle(r(330.0)), NodeClass::Reversal);
        assert_eq!(EndState::of_angle(r(100.0)), EndState::Closed);
        assert_eq!(EndState::of_angle(r(180.0)), EndState::Open);
        let s = EdgeState {
            left: EndState::Closed,
            right: EndState::Open,
        };
        assert_eq!(s.to_string(), "1-0");
        assert_eq!(s.rank(), 1);
    }

    /// `NodeClass::at` must agree with the trigonometric classification everywhere,
    /// including exactly on and within rounding of the thresholds.
    #[test]
    fn fast_class_agrees_with_atan2() {
        let b = Point::new(0.3, -0.7);
        let mut rng = crate::testing::Rng::new(0x9e37_79b9_7f4a_7c15);
        let mut rnd = || rng.f64();
        let mut checked = 0;
        let mut angles: Vec<f64> = (0..=3600).map(|k| (k as f64 * 0.1).to_radians()).collect();
        for t in [0.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0, 360.0] {
            for k in -40..=40 {
                let r: f64 = t;
                angles.push(r.to_radians() + k as f64 * 1e-15);
                angles.push(r.to_radians() + k as f64 * 1e-10);
            }
        }
        for _ in 0..20_000 {
            angles.push(rnd() * std::f64::consts::TAU);
        }
        for &alpha in &angles {
            let r1 = 0.01 + 10.0 * rnd();
            let r2 = 0.01 + 10.0 * rnd();
            let phi = rnd() * std::f64::consts::TAU;
            let c = b + Point::new(phi.cos(), phi.sin()) * r1;
            let a = b + Point::new((phi + alpha).cos(), (phi + alpha).sin()) * r2;
            assert_eq!(
                NodeClass::at(a, b, c),
                NodeClass::of_angle(interior_angle(a, b, c)),
                "angle {alpha} rad"
            );
            checked += 1;
        }
        // Exact threshold directions and degenerate input.
        let o = Point::new(0.0, 0.0);
        let x = Point::new(1.0, 0.0);
        for a in [
            Point::new(-1.0, 1.0),
            Point::new(-1.0, -1.0),
            Point::new(1.0, -1.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, -0.0),
            Point::new(1.0, 1e-300),
            Point::new(1.0, -1e-300),
            Point::new(-1.0, 0.0),
            Point::new(-1.0, -0.0),
            Point::new(-1.0, 1e-300),
            Point::new(-1.0, -1e-300),
            Point::new(0.0, 1.0),
            Point::new(0.0, -1.0),
            Point::new(0.0, 0.0),
            Point::new(f64::NAN, 0.0),
        ] {
            assert_eq!(
                NodeClass::at(a, o, x),
                NodeClass::of_angle(interior_angle(a, o, x))
            );
            checked += 1;
        }
        assert!(checked > 20_000);
    }
}
