//! Pave every given domain file and print element counts, timings and validity.
//! `cargo run --release -p quadpave --example pave_domains -- [--raw] [--no-cleanup] [--census] [--move-steps N] [--dump DIR] [--svg DIR] [--trace FILE] [--check] ../shared/domains/*.json`
//! (`--check` verifies the front and every element after each paving step: debug builds only;
//! `--census` prints the irregular configurations left, see `quadpave::cleanup::census`, and
//! the clean-up's time and counts; `--move-steps N` sets `CleanupOptions::move_steps`;
//! `--dump DIR` and `--svg DIR` write each mesh as DIR/NAME.json and DIR/NAME.svg, the README
//! pictures are `--svg docs/img`).
//! The scale series, with peak memory: `for s in 1e3 1e4 1e5 1e6; do /usr/bin/time -f "%M KiB"
//! target/release/examples/pave_domains ../shared/domains/scale_$s.json; done`.
use quadpave::{io, quality, MeshOptions};

fn main() {
    let mut opts = MeshOptions::default();
    let mut files = Vec::new();
    let mut census = false;
    let mut dump: Option<String> = None;
    let mut svg: Option<String> = None;
    let mut cleanup_opts = quadpave::cleanup::CleanupOptions::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--trace" => opts.trace = args.next().map(Into::into),
            "--raw" => {
                opts.cleanup = false;
                opts.smooth = false;
            }
            "--no-cleanup" => opts.cleanup = false,
            "--check" => opts.check_front = true,
            "--census" => census = true,
            "--dump" => dump = args.next(),
            "--svg" => svg = args.next(),
            "--move-steps" => {
                cleanup_opts.move_steps = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .expect("--move-steps N");
                census = true;
            }
            _ => files.push(a),
        }
    }
    for f in files {
        let d = match io::read_domain(f.as_ref()) {
            Ok(d) => d,
            Err(e) => {
                println!("{f}: {e}");
                continue;
            }
        };
        // The whole pipeline goes through the library (with its strategy retries); the
        // staged options run the first strategy's paving and only the steps asked for.
        let mut census_line = None;
        let (m, tp, stages, tt, attempts) = if opts.cleanup && opts.smooth && !census {
            match quadpave::mesh_with_stats(&d, &opts) {
                Ok((m, st)) => (
                    m,
                    st.pave,
                    Some((st.cleanup, st.smooth)),
                    st.total,
                    st.attempts,
                ),
                Err(e) => {
                    println!("{f}: {e}");
                    continue;
                }
            }
        } else {
            let t = std::time::Instant::now();
            let mut work = match quadpave::pave::pave(&d, &opts) {
                Ok(m) => m,
                Err(e) => {
                    println!("{f}: {e}");
                    continue;
                }
            };
            let tp = t.elapsed();
            if opts.cleanup {
                // With --census, the clean-up is timed as the fastest of 5 runs on copies.
                let mut fastest = std::time::Duration::MAX;
                for _ in 0..if census { 5 } else { 0 } {
                    let mut copy = work.clone();
                    let t = std::time::Instant::now();
                    quadpave::cleanup::cleanup_with(&mut copy, &cleanup_opts);
                    fastest = fastest.min(t.elapsed());
                }
                let st = quadpave::cleanup::cleanup_with(&mut work, &cleanup_opts);
                if census {
                    println!("{:<16} clean-up {:.2?}: {st:?}", d.name, fastest);
                }
            }
            if opts.smooth {
                quadpave::smooth::smooth(&mut work, &Default::default());
            }
            if census {
                census_line = Some(quadpave::cleanup::census::Census::of(&work).to_string());
            }
            (work.compact(), tp, None, t.elapsed(), 1)
        };
        for dir in [&dump, &svg].into_iter().flatten() {
            std::fs::create_dir_all(dir).expect("create the output directory");
        }
        if let Some(dir) = &dump {
            let path = format!("{dir}/{}.json", d.name);
            std::fs::write(&path, io::json_mesh::write(&m)).expect("write the mesh");
        }
        if let Some(dir) = &svg {
            let path = format!("{dir}/{}.svg", d.name);
            let pic = io::mesh_to_string(&m, io::OutputFormat::Svg);
            std::fs::write(&path, pic).expect("write the picture");
        }
        let ok = m.sanity_check(&d);
        let r = quality::report(&m.points, &m.quads);
        println!(
            "{:<16} quads {:>7} pave {:>8.2?}{} total {:>8.2?} ({:.1} µs/quad) attempts {} valid {} | {}",
            d.name,
            m.quads.len(),
            tp,
            stages
                .map(|(c, s)| format!(" clean-up {c:>8.2?} smooth {s:>8.2?}"))
                .unwrap_or_default(),
            tt,
            tt.as_secs_f64() * 1e6 / m.quads.len().max(1) as f64,
            attempts,
            ok.as_ref()
                .map(|_| "yes".to_string())
                .unwrap_or_else(|e| format!(
                    "NO ({} defects: {})",
                    e.0.len(),
                    e.0.first().cloned().unwrap_or_default()
                )),
            r.summary()
        );
        let bins: Vec<String> = r
            .qeas_histogram
            .iter()
            .map(|b| b.count.to_string())
            .collect();
        let tangled = m
            .quads
            .iter()
            .filter(|q| !quadpave::geom::is_strictly_convex(&q.map(|n| m.points[n as usize])))
            .count();
        println!(
            "{:<16} Table 1 bins (QEAS 0-0.1 / … / 0.5-1): {} | not strictly convex {tangled}",
            "",
            bins.join(" / ")
        );
        if let Some(c) = census_line {
            println!("{:<16} {c}", "");
        }
    }
}
