//! Element quality (QEAS, angles, scaled Jacobian, aspect ratio) and the mesh report.

use crate::geom::Point;

/// Quality measures of one quad.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct QuadQuality {
    /// Equiangle skewness (paper eq. 2): max((θmax − 90)/90, (90 − θmin)/90); 0 for a square.
    pub qeas: f64,
    /// Smallest interior angle, degrees.
    pub min_angle: f64,
    /// Largest interior angle, degrees.
    pub max_angle: f64,
    /// Smallest corner Jacobian divided by the lengths of its two edges (1 for a rectangle,
    /// ≤ 0 for an inverted or non-convex quad).
    pub scaled_jacobian: f64,
    /// Longest edge over shortest edge.
    pub aspect_ratio: f64,
}

/// Quality of a quad given by its four corners, counter-clockwise.
pub fn quad_quality(p: [Point; 4]) -> QuadQuality {
    let mut min_a = f64::INFINITY;
    let mut max_a = f64::NEG_INFINITY;
    let mut sj = f64::INFINITY;
    let mut lmin = f64::INFINITY;
    let mut lmax: f64 = 0.0;
    for i in 0..4 {
        let prev = p[(i + 3) % 4];
        let cur = p[i];
        let next = p[(i + 1) % 4];
        let u = next - cur;
        let v = prev - cur;
        let (lu, lv) = (u.norm(), v.norm());
        lmin = lmin.min(lu);
        lmax = lmax.max(lu);
        let cross = u.cross(v);
        let j = if lu > 0.0 && lv > 0.0 { cross / (lu * lv) } else { -1.0 };
        sj = sj.min(j);
        // Interior angle in (0, 360): reflex corners of non-convex quads count as > 180.
        let mut a = cross.atan2(u.dot(v)).to_degrees();
        if a < 0.0 {
            a += 360.0;
        }
        min_a = min_a.min(a);
        max_a = max_a.max(a);
    }
    let qeas = ((max_a - 90.0) / 90.0).max((90.0 - min_a) / 90.0).clamp(0.0, 1.0);
    QuadQuality {
        qeas,
        min_angle: min_a,
        max_angle: max_a,
        scaled_jacobian: sj,
        aspect_ratio: if lmin > 0.0 { lmax / lmin } else { f64::INFINITY },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_rhombus_and_dart() {
        let sq = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(0.0, 1.0),
        ];
        let q = quad_quality(sq);
        assert!(q.qeas.abs() < 1e-12 && (q.scaled_jacobian - 1.0).abs() < 1e-12);
        // Rhombus with 60° and 120° corners: QEAS = 30/90.
        let s = 3f64.sqrt() / 2.0;
        let rh = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.5, s),
            Point::new(0.5, s),
        ];
        let q = quad_quality(rh);
        assert!((q.qeas - 1.0 / 3.0).abs() < 1e-12, "{q:?}");
        assert!((q.min_angle - 60.0).abs() < 1e-9 && (q.max_angle - 120.0).abs() < 1e-9);
        assert!((q.scaled_jacobian - s).abs() < 1e-12);
        // A dart (non-convex) has a negative scaled Jacobian and QEAS 1.
        let dart = [
            Point::new(0.0, 0.0),
            Point::new(2.0, 1.0),
            Point::new(0.0, 2.0),
            Point::new(0.5, 1.0),
        ];
        let q = quad_quality(dart);
        assert!(q.scaled_jacobian < 0.0 && q.qeas == 1.0 && q.max_angle > 180.0);
    }
}
