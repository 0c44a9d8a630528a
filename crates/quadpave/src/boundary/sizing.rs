//! Size functions along a curve piece: piecewise-linear target edge length `h(s)` over
//! arclength. Nodes go where `N(s) = ∫ ds / h` passes equal steps; a linear `h` then gives an
//! exact geometric progression of edge lengths, which is what grading and smoothing use.

/// A straight line `h(s) = h0 + slope * s`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct SizeLine {
    pub h0: f64,
    pub slope: f64,
}

impl SizeLine {
    pub fn at(&self, s: f64) -> f64 {
        self.h0 + self.slope * s
    }
}

/// A positive piecewise-linear size function on `[0, len]`, knots `(s, h)` in increasing `s`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SizeFn {
    knots: Vec<(f64, f64)>,
}

impl SizeFn {
    /// Linear from `a` at the start to `b` at the end.
    pub fn linear(len: f64, a: f64, b: f64) -> Self {
        SizeFn {
            knots: vec![(0.0, a), (len, b)],
        }
    }

    /// The lower envelope of `lines` on `[0, len]` (every line must be positive there, which
    /// holds for the callers: sizes and cones starting at positive values).
    #[cfg(test)]
    pub fn min_of(len: f64, lines: &[SizeLine]) -> Self {
        SizeFn::envelope(len, lines, &[])
    }

    /// `max(min(upper), max(lower))` on `[0, len]`: limits from above, floors from below (the
    /// floors win). `upper` must not be empty; the result must be positive (callers' lines are).
    pub fn envelope(len: f64, upper: &[SizeLine], lower: &[SizeLine]) -> Self {
        let all: Vec<SizeLine> = upper.iter().chain(lower).copied().collect();
        let mut breaks = vec![0.0, len];
        for (i, p) in all.iter().enumerate() {
            for q in &all[i + 1..] {
                let ds = p.slope - q.slope;
                if ds != 0.0 {
                    let s = (q.h0 - p.h0) / ds;
                    if s > 0.0 && s < len {
                        breaks.push(s);
                    }
                }
            }
        }
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let at = |s: f64| {
            let top = upper.iter().map(|l| l.at(s)).fold(f64::INFINITY, f64::min);
            lower.iter().map(|l| l.at(s)).fold(top, f64::max)
        };
        SizeFn {
            knots: breaks.into_iter().map(|s| (s, at(s))).collect(),
        }
    }

    #[cfg(test)]
    pub fn start(&self) -> f64 {
        self.knots[0].1
    }

    #[cfg(test)]
    pub fn end(&self) -> f64 {
        self.knots[self.knots.len() - 1].1
    }

    /// `N(len) = ∫ ds / h`: the ideal number of edges.
    pub fn integral(&self) -> f64 {
        self.knots
            .windows(2)
            .map(|w| piece_integral(w[1].0 - w[0].0, w[0].1, w[1].1))
            .sum()
    }

    /// Arclength positions of the `m - 1` interior nodes when the piece gets `m` edges, pushed
    /// onto `out` in increasing order.
    pub fn place(&self, m: usize, out: &mut Vec<f64>) {
        let total = self.integral();
        let step = total / m as f64;
        let mut j = 1;
        let mut seg = 0;
        let mut before = 0.0; // N at the start of knot interval `seg`
        while j < m {
            let target = step * j as f64;
            let (s0, h0) = self.knots[seg];
            let (s1, h1) = self.knots[seg + 1];
            let n_seg = piece_integral(s1 - s0, h0, h1);
            if target > before + n_seg && seg + 2 < self.knots.len() {
                before += n_seg;
                seg += 1;
                continue;
            }
            let x = piece_inverse(s1 - s0, h0, h1, target - before);
            out.push((s0 + x).clamp(s0, s1));
            j += 1;
        }
    }
}

/// `∫_0^len dx / h(x)` for `h` linear from `a` to `b`.
fn piece_integral(len: f64, a: f64, b: f64) -> f64 {
    if len <= 0.0 {
        return 0.0;
    }
    let k = (b - a) / len;
    let z = k * len / a;
    if z.abs() < 1e-8 {
        len / a * (1.0 - 0.5 * z)
    } else {
        (z).ln_1p() / k
    }
}

/// The `x` with `∫_0^x dx / h = n` for `h` linear from `a` to `b` over `len`.
fn piece_inverse(len: f64, a: f64, b: f64, n: f64) -> f64 {
    if len <= 0.0 {
        return 0.0;
    }
    let k = (b - a) / len;
    let kn = k * n;
    let x = if kn.abs() < 1e-8 {
        a * n * (1.0 + 0.5 * kn)
    } else {
        kn.exp_m1() * a / k
    };
    x.clamp(0.0, len)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edges(f: &SizeFn, len: f64, m: usize) -> Vec<f64> {
        let mut s = vec![0.0];
        f.place(m, &mut s);
        s.push(len);
        s.windows(2).map(|w| w[1] - w[0]).collect()
    }

    #[test]
    fn uniform_and_geometric() {
        let f = SizeFn::linear(10.0, 1.0, 1.0);
        assert!((f.integral() - 10.0).abs() < 1e-12);
        for e in edges(&f, 10.0, 10) {
            assert!((e - 1.0).abs() < 1e-12);
        }
        // Linear size gives an exact geometric progression.
        let f = SizeFn::linear(10.0, 0.2, 2.0);
        let m = f.integral().round() as usize;
        let e = edges(&f, 10.0, m);
        let q = e[1] / e[0];
        assert!(q > 1.0);
        for w in e.windows(2) {
            assert!((w[1] / w[0] - q).abs() < 1e-9, "{:?}", e);
        }
        assert!((e.iter().sum::<f64>() - 10.0).abs() < 1e-12);
    }

    #[test]
    fn envelope_of_lines() {
        let f = SizeFn::min_of(
            10.0,
            &[
                SizeLine {
                    h0: 1.0,
                    slope: 0.0,
                },
                SizeLine {
                    h0: 0.1,
                    slope: 0.3,
                },
                SizeLine {
                    h0: 0.1 + 3.0,
                    slope: -0.3,
                },
            ],
        );
        assert!((f.start() - 0.1).abs() < 1e-15 && (f.end() - 0.1).abs() < 1e-12);
        let expect = 2.0 * (1.0f64 / 0.1).ln() / 0.3 + 4.0;
        assert!((f.integral() - expect).abs() < 1e-12, "{}", f.integral());
        // A floor lifts the start.
        let g = SizeFn::envelope(
            10.0,
            &[SizeLine {
                h0: 1.0,
                slope: 0.0,
            }],
            &[SizeLine {
                h0: 3.0,
                slope: -1.0,
            }],
        );
        assert_eq!(g.knots, vec![(0.0, 3.0), (2.0, 1.0), (10.0, 1.0)]);
        let m = f.integral().round() as usize;
        let e = edges(&f, 10.0, m);
        assert_eq!(e.len(), m);
        for w in e.windows(2) {
            let r = (w[1] / w[0]).max(w[0] / w[1]);
            assert!(r < 1.4, "{r}");
        }
    }
}
