//! Debug trace: a JSON-lines event log of the paving, one event per step, so a failure can
//! be seen (replayed, plotted) rather than guessed.
//!
//! Every step carries the elements it made. The whole front is written at a step only while
//! that keeps the fronts within [`FRONT_POINTS_PER_STEP`] points per step: a small front
//! comes with every step, a front of `k` times that size with every `k`-th step. Writing it at
//! every step made the trace quadratic in the mesh size (16 GB for 164k elements); this way it
//! stays linear. The labelled snapshots ([`Trace::front`]: start, stuck, reopened, failed,
//! done) always carry the whole front and every element.

use std::io::Write;

use crate::front::Front;
use crate::mesh::Mesh;

/// Front points a step may add to the trace (see the module text).
pub const FRONT_POINTS_PER_STEP: usize = 256;

/// Writes events when enabled; does nothing otherwise.
pub struct Trace {
    out: Option<std::io::BufWriter<std::fs::File>>,
    step: u64,
    /// Quad slots already written: each event carries only the elements made since.
    quads_seen: usize,
    /// Front points the coming steps may still write (never more than one whole front, so
    /// a long run of small fronts does not turn into a burst of large ones).
    credit: usize,
}

impl Trace {
    /// A trace written to `path`, if any; `append` keeps what an earlier paving attempt wrote
    /// there (the attempt that failed is the one to look at).
    pub fn open(path: Option<&std::path::Path>, append: bool) -> crate::Result<Trace> {
        let out = match path {
            Some(p) => Some(std::io::BufWriter::new(
                std::fs::OpenOptions::new()
                    .write(true)
                    .create(true)
                    .append(append)
                    .truncate(!append)
                    .open(p)
                    .map_err(|e| crate::Error::io(p, e))?,
            )),
            None => None,
        };
        Ok(Trace {
            out,
            step: 0,
            quads_seen: 0,
            credit: 0,
        })
    }

    pub fn enabled(&self) -> bool {
        self.out.is_some()
    }

    /// One paving step: `op` with a free-form JSON payload, the elements it made as corner
    /// coordinates and, when the budget allows, the whole front after it (`loops`: every
    /// loop's node coordinates): enough to draw each step without the mesh.
    pub fn event(&mut self, op: &str, payload: serde_json::Value, front: &Front, mesh: &Mesh) {
        if !self.enabled() {
            return;
        }
        let new_quads = self.new_quads(mesh);
        let mut line = serde_json::json!({
            "op": op,
            "data": payload,
            "new_quads": new_quads,
        });
        let points: usize = front.live_loops().map(|l| front.loop_len(l)).sum();
        self.credit = (self.credit + FRONT_POINTS_PER_STEP).min(points);
        if self.credit >= points {
            self.credit = 0;
            line["loops"] = loops(front, mesh).into();
        }
        self.write(line);
    }

    /// A labelled snapshot: the front and every element so far (at the start, when the
    /// paving is stuck, after a region is reopened, at the end).
    pub fn front(&mut self, label: &str, front: &Front, mesh: &Mesh) {
        if !self.enabled() {
            return;
        }
        self.quads_seen = mesh.quad_slots();
        let elements: Vec<[[f64; 2]; 4]> = mesh.live_quads().map(|q| corners(mesh, q)).collect();
        self.write(serde_json::json!({
            "op": "front",
            "data": {"label": label, "loops": loops(front, mesh), "quads": mesh.quad_count(), "elements": elements},
        }));
    }

    /// The live elements made since the last event.
    fn new_quads(&mut self, mesh: &Mesh) -> Vec<[[f64; 2]; 4]> {
        let from = self.quads_seen.min(mesh.quad_slots());
        self.quads_seen = mesh.quad_slots();
        (from..mesh.quad_slots())
            .map(|k| crate::mesh::QuadId(k as u32))
            .filter(|&q| mesh.quad_alive(q))
            .map(|q| corners(mesh, q))
            .collect()
    }

    fn write(&mut self, mut line: serde_json::Value) {
        self.step += 1;
        line["step"] = self.step.into();
        if let Some(w) = self.out.as_mut() {
            let _ = writeln!(w, "{line}");
        }
    }
}

fn corners(mesh: &Mesh, q: crate::mesh::QuadId) -> [[f64; 2]; 4] {
    mesh.quad(q).map(|n| mesh.pos(n).into())
}

/// Every loop of the front, as its nodes' coordinates.
fn loops(front: &Front, mesh: &Mesh) -> Vec<serde_json::Value> {
    front
        .loop_ids()
        .map(|l| {
            let pts: Vec<[f64; 2]> = front
                .loop_entries(l)
                .iter()
                .map(|&e| mesh.pos(front.node(e)).into())
                .collect();
            serde_json::json!({"loop": l.0, "points": pts})
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::FRONT_POINTS_PER_STEP;
    use crate::testing::{paving_trace, shared_domain};

    /// Checks what every trace must hold and returns, per step, the lengths of the front's
    /// loops it carries (`None`: no front at that step).
    fn fronts_per_step(name: &str) -> Vec<Option<Vec<usize>>> {
        let (mesh, lines) = paving_trace(&shared_domain(name));
        // Replayed, the snapshots and the elements the steps made since give the paving's
        // elements (a reopened region's are dropped at its snapshot), so each step can be drawn.
        let mut drawn = 0;
        for l in &lines {
            if l["op"] == "front" {
                let elements = l["data"]["elements"].as_array().unwrap().len();
                if l["data"]["label"] == "done" {
                    assert_eq!(drawn, elements, "{name}: the steps do not add up");
                }
                drawn = elements;
            } else {
                drawn += l["new_quads"].as_array().unwrap().len();
            }
        }
        assert_eq!(lines.last().unwrap()["data"]["label"], "done");
        assert_eq!(drawn, mesh.quad_count(), "{name}");
        assert_eq!(
            lines
                .iter()
                .map(|l| l["step"].as_u64().unwrap())
                .collect::<Vec<_>>(),
            (1..=lines.len() as u64).collect::<Vec<_>>()
        );
        lines
            .iter()
            .filter(|l| l["op"] != "front")
            .map(|s| {
                s.get("loops").map(|loops| {
                    loops
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|l| l["points"].as_array().unwrap().len())
                        .collect()
                })
            })
            .collect()
    }

    /// `pit`'s front is small: every step carries it.
    #[test]
    fn every_step_of_a_small_front_carries_the_front_and_the_elements_it_made() {
        let fronts = fronts_per_step("pit");
        assert!(fronts.len() > 100, "{} steps", fronts.len());
        for (k, f) in fronts.iter().enumerate() {
            let loops = f.as_ref().unwrap_or_else(|| panic!("step {k}: no front"));
            assert!(loops.iter().sum::<usize>() <= FRONT_POINTS_PER_STEP);
            // pit's boundary has no odd loop, and paving keeps each loop even.
            assert!(loops.iter().all(|n| n % 2 == 0), "step {k}: {loops:?}");
        }
    }

    /// `perforated`'s front (638 boundary nodes) is over the budget: the fronts written stay
    /// within it on every stretch of steps, so the trace is linear in the paving's length,
    /// and the budget is used (638 points take 3 steps of it; the front shrinks as it paves).
    #[test]
    fn a_large_front_is_written_within_the_budget() {
        let fronts = fronts_per_step("perforated");
        let mut since = 0;
        let mut written = 0;
        for (k, f) in fronts.iter().enumerate() {
            since += 1;
            if let Some(loops) = f {
                let n: usize = loops.iter().sum();
                assert!(
                    n <= since * FRONT_POINTS_PER_STEP,
                    "step {k}: {n} front points after {since} steps"
                );
                since = 0;
                written += 1;
            }
        }
        assert!(written < fronts.len(), "every step carried the whole front");
        assert!(
            4 * written > fronts.len(),
            "{written} fronts in {} steps",
            fronts.len()
        );
    }
}
