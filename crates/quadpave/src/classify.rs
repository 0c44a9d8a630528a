//! Step 2b: classification of front nodes by interior angle (§3.1.1, Figure 2) and of front
//! edges by state (Q-Morph's 1-1 / 1-0 / 0-1 / 0-0, Figure 1).

use crate::front::{EntryId, Front};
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
    pub fn of(front: &Front, mesh: &Mesh, e: EntryId) -> EdgeState {
        EdgeState {
            left: EndState::of_angle(front.angle(mesh, e)),
            right: EndState::of_angle(front.angle(mesh, front.next(e))),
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
}
