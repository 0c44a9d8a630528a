//! Debug trace: a JSON-lines event log of the paving, one event per step, so a failure can
//! be seen (replayed, plotted) rather than guessed.

use std::io::Write;

use crate::front::{Front, LoopId};
use crate::mesh::Mesh;

/// Writes events when enabled; does nothing otherwise.
pub struct Trace {
    out: Option<std::io::BufWriter<std::fs::File>>,
    step: u64,
}

impl Trace {
    pub fn open(path: Option<&std::path::Path>) -> crate::Result<Trace> {
        let out = match path {
            Some(p) => Some(std::io::BufWriter::new(
                std::fs::File::create(p).map_err(|e| crate::Error::io(p, e))?,
            )),
            None => None,
        };
        Ok(Trace { out, step: 0 })
    }

    pub fn enabled(&self) -> bool {
        self.out.is_some()
    }

    /// One event: `op` with a free-form JSON payload.
    pub fn event(&mut self, op: &str, payload: serde_json::Value) {
        self.step += 1;
        if let Some(w) = self.out.as_mut() {
            let line = serde_json::json!({"step": self.step, "op": op, "data": payload});
            let _ = writeln!(w, "{line}");
        }
    }

    /// The whole front (every loop's node coordinates).
    pub fn front(&mut self, label: &str, front: &Front, mesh: &Mesh) {
        if !self.enabled() {
            return;
        }
        let loops: Vec<serde_json::Value> = front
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
            .collect();
        // The elements so far, as corner coordinates, so a viewer needs nothing else.
        let elements: Vec<[[f64; 2]; 4]> = (0..mesh.quad_slots() as u32)
            .map(crate::mesh::QuadId)
            .filter(|&q| mesh.quad_alive(q))
            .map(|q| mesh.quad(q).map(|n| mesh.pos(n).into()))
            .collect();
        self.event(
            "front",
            serde_json::json!({"label": label, "loops": loops, "quads": mesh.quad_count(), "elements": elements}),
        );
    }
}
