//! A `beltsim-rapier serve` of this build on an ephemeral loopback port, for the API and browser
//! tests; killed when dropped.

use std::io::{BufRead, BufReader};
use std::process::{Child, Stdio};
use std::time::Duration;

pub struct Server {
    child: Child,
    /// `http://127.0.0.1:PORT`, without the trailing slash.
    pub url: String,
}

impl Server {
    /// Starts the server with `args` after `serve --port 0` and waits for the URL it prints.
    pub fn start(args: &[&str]) -> Server {
        let mut child = super::bin()
            .args(["serve", "--port", "0"])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("the binary starts");
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        let first = lines
            .next()
            .expect("serve prints its URL")
            .expect("stdout is text");
        let url = first
            .strip_prefix("playground: ")
            .unwrap_or_else(|| panic!("unexpected first line {first:?}"))
            .trim_end_matches('/')
            .to_string();
        // The rest of stdout is drained so the server never blocks on a full pipe.
        std::thread::spawn(move || for _ in lines {});
        Server { child, url }
    }

    pub fn agent(timeout: Duration) -> ureq::Agent {
        ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(timeout))
            .build()
            .into()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The obstacle example made small: 150 disks, a steady window after 10 crossings with at least
/// 20 disks left, stopped after 80 crossings (a second or two of the reference engine).
pub fn small_obstacle() -> serde_json::Value {
    serde_json::json!({
        "disks": { "count": 150 },
        "barrier": { "kind": "obstacle", "aperture": 8.0, "obstacle_diameter": 4.0, "obstacle_distance": 6.0 },
        "measure": { "transient_crossings": 10, "min_pile": 20, "batches": 5 },
        "run": { "max_crossings": 80 }
    })
}
