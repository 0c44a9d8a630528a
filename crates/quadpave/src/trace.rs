//! Debug trace: a JSON-lines event log of the paving, one event per step, so a failure can
//! be seen (replayed, plotted) rather than guessed.

use std::io::Write;

use crate::front::{Front, LoopId};
use crate::mesh::Mesh;

/// Writes events when enabled; does nothing otherwise.
pub struct Trace {
    out: Option<std::io::BufWriter<std::fs::File>>,
    step: u64,
    /// Quad slots already written: each event carries only the elements made since.
    quads_seen: usize,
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
        })
    }

    pub fn enabled(&self) -> bool {
        self.out.is_some()
    }

    /// One paving step: `op` with a free-form JSON payload, the whole front after it (every
    /// loop's node coordinates) and the elements it made, as corner coordinates: enough to
    /// draw each step without the mesh.
    pub fn event(&mut self, op: &str, payload: serde_json::Value, front: &Front, mesh: &Mesh) {
        if !self.enabled() {
            return;
        }
        let new_quads = self.new_quads(mesh);
        self.write(serde_json::json!({
            "op": op,
            "data": payload,
            "loops": loops(front, mesh),
            "new_quads": new_quads,
        }));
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
        .collect::<Vec<LoopId>>()
        .into_iter()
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
    use crate::testing::{paving_trace, shared_domain};

    /// The trace of `pit`: every step carries the whole front (even loops only), and the
    /// elements the steps made add up to the paving's elements, so each step can be drawn.
    #[test]
    fn every_step_carries_the_front_and_the_elements_it_made() {
        let (mesh, lines) = paving_trace(&shared_domain("pit"));
        let steps: Vec<&serde_json::Value> = lines.iter().filter(|l| l["op"] != "front").collect();
        assert!(steps.len() > 100, "{} steps", steps.len());
        let mut made = 0;
        for (k, s) in steps.iter().enumerate() {
            let loops = s["loops"]
                .as_array()
                .unwrap_or_else(|| panic!("step {k}: {s}"));
            for l in loops {
                assert_eq!(l["points"].as_array().unwrap().len() % 2, 0, "step {k}");
            }
            made += s["new_quads"].as_array().unwrap().len();
        }
        assert_eq!(made, mesh.quad_count());
        let done = lines.last().unwrap();
        assert_eq!(done["data"]["label"], "done");
        assert_eq!(
            done["data"]["elements"].as_array().unwrap().len(),
            mesh.quad_count()
        );
        assert_eq!(
            lines
                .iter()
                .map(|l| l["step"].as_u64().unwrap())
                .collect::<Vec<_>>(),
            (1..=lines.len() as u64).collect::<Vec<_>>()
        );
    }
}
