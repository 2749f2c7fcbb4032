//! The playground in a real browser: headless Chromium (Debian's `chromium`, installed by
//! `.ci/run`) loads the page, picks the obstacle example, makes it small, presses Run, waits until
//! the canvas has drawn frames and the Q readout shows a number, and saves a screenshot. Any
//! uncaught exception or console error of the page fails the test.
//!
//! Chromium is driven through its DevTools protocol over a WebSocket. Without Chromium the test
//! prints that it was skipped, unless BELTSIM_REQUIRE_CHROMIUM=1 (which `.ci/run` sets).
//! BELTSIM_SCREENSHOT=FILE also writes the screenshot there (validation/playground/ has one).

use crate::common;

use base64::Engine as _;
use common::server::Server;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::{stream::MaybeTlsStream, Message, WebSocket};

fn chromium() -> Option<&'static str> {
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .find(|p| std::path::Path::new(p).exists())
}

/// A headless Chromium with a fresh profile, killed (and its profile removed) when dropped.
struct Browser {
    child: Child,
    profile: std::path::PathBuf,
    ws: WebSocket<MaybeTlsStream<TcpStream>>,
    next_id: u64,
    session: Option<String>,
    /// The page's uncaught exceptions and console errors, as they were reported.
    js_errors: Vec<String>,
}

impl Browser {
    fn start(exe: &str) -> Browser {
        let profile = std::env::temp_dir().join(format!("beltsim-chromium-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&profile);
        let mut child = Command::new(exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--remote-debugging-port=0",
                "--window-size=1400,1200",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("chromium starts");
        let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
        let url = loop {
            let line = lines
                .next()
                .expect("chromium prints its DevTools address")
                .unwrap();
            if let Some(rest) = line.split("DevTools listening on ").nth(1) {
                break rest.trim().to_string();
            }
        };
        std::thread::spawn(move || for _ in lines {});
        let (ws, _) = tungstenite::connect(url.as_str()).expect("the DevTools socket opens");
        if let MaybeTlsStream::Plain(s) = ws.get_ref() {
            s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
        }
        Browser {
            child,
            profile,
            ws,
            next_id: 0,
            session: None,
            js_errors: Vec::new(),
        }
    }

    /// Sends one command (to the page once attached) and waits for its answer, noting the
    /// page's errors among the events that arrive meanwhile.
    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({ "id": id, "method": method, "params": params });
        if let Some(s) = &self.session {
            msg["sessionId"] = json!(s);
        }
        self.ws.send(Message::text(msg.to_string())).unwrap();
        loop {
            let text = match self.ws.read().expect("DevTools answers") {
                Message::Text(t) => t.to_string(),
                _ => continue,
            };
            let m: Value = serde_json::from_str(&text).unwrap();
            if m["id"] == id {
                assert!(m.get("error").is_none(), "{method}: {m}");
                return m["result"].clone();
            }
            self.note(&m);
        }
    }

    fn note(&mut self, m: &Value) {
        let p = &m["params"];
        match m["method"].as_str() {
            Some("Runtime.exceptionThrown") => self.js_errors.push(format!(
                "exception: {}",
                p["exceptionDetails"]["exception"]["description"]
                    .as_str()
                    .or(p["exceptionDetails"]["text"].as_str())
                    .unwrap_or("?")
            )),
            Some("Runtime.consoleAPICalled") if p["type"] == "error" => {
                self.js_errors.push(format!("console.error: {}", p["args"]))
            }
            Some("Log.entryAdded")
                if p["entry"]["level"] == "error" && p["entry"]["source"] == "javascript" =>
            {
                self.js_errors.push(format!("log: {}", p["entry"]["text"]))
            }
            _ => {}
        }
    }

    fn open(&mut self, url: &str) {
        let target = self.call("Target.createTarget", json!({ "url": "about:blank" }));
        let attached = self.call(
            "Target.attachToTarget",
            json!({ "targetId": target["targetId"], "flatten": true }),
        );
        self.session = Some(attached["sessionId"].as_str().unwrap().to_string());
        self.call("Runtime.enable", json!({}));
        self.call("Log.enable", json!({}));
        self.call("Page.enable", json!({}));
        self.call("Page.navigate", json!({ "url": url }));
    }

    /// The value of a JavaScript expression in the page.
    fn eval(&mut self, expression: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({ "expression": expression, "returnByValue": true, "awaitPromise": true }),
        );
        assert!(r.get("exceptionDetails").is_none(), "{expression}: {r}");
        r["result"]["value"].clone()
    }

    /// Polls `expression` until it is true.
    fn wait_for(&mut self, what: &str, expression: &str, timeout: Duration) {
        let t0 = Instant::now();
        while self.eval(expression) != json!(true) {
            assert!(t0.elapsed() < timeout, "waited {timeout:?} for {what}");
            assert!(
                self.js_errors.is_empty(),
                "the page logged errors: {:?}",
                self.js_errors
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

#[test]
fn the_page_runs_the_obstacle_example_in_chromium() {
    let Some(exe) = chromium() else {
        if std::env::var("BELTSIM_REQUIRE_CHROMIUM").as_deref() == Ok("1") {
            panic!("BELTSIM_REQUIRE_CHROMIUM=1 but /usr/bin/chromium is not installed");
        }
        eprintln!("SKIPPED: no Chromium (apt-get install chromium); set BELTSIM_REQUIRE_CHROMIUM=1 to make this a failure");
        return;
    };
    let server = Server::start(&[]);
    let mut b = Browser::start(exe);
    b.open(&format!("{}/", server.url));
    let minute = Duration::from_secs(60);
    b.wait_for(
        "the examples and the first drawing",
        "document.querySelectorAll('#example option').length > 0 && document.getElementById('drawing').naturalWidth > 0",
        minute,
    );
    b.eval("(() => { const s = document.getElementById('example'); s.value = 'obstacle'; s.dispatchEvent(new Event('change')); return true; })()");
    b.wait_for(
        "the obstacle builder in the form",
        "document.getElementById('kind').value === 'obstacle' && !document.querySelector('[data-key=\"barrier.obstacle_diameter\"]').closest('.row').classList.contains('hidden')",
        minute,
    );
    // Small enough for CI: the same edits a person makes in the form. BELTSIM_PLAYGROUND_DISKS
    // sets N for a measurement (validation/playground/README.md).
    let disks = std::env::var("BELTSIM_PLAYGROUND_DISKS").unwrap_or_else(|_| "150".into());
    for (key, value) in [
        ("disks.count", disks.as_str()),
        ("measure.transient_crossings", "10"),
        ("measure.min_pile", "20"),
        ("run.max_crossings", "80"),
    ] {
        b.eval(&format!(
            "(() => {{ const e = document.querySelector('[data-key=\"{key}\"]'); e.value = '{value}'; e.dispatchEvent(new Event('input')); return true; }})()"
        ));
    }
    b.wait_for(
        "the edits in the JSON and a redraw without errors",
        &format!("JSON.parse(document.getElementById('json').value).disks.count === {disks} && window.playground.redrawMs.length >= 2 && document.querySelectorAll('.invalid').length === 0"),
        minute,
    );
    b.eval("document.getElementById('run').click(), true");
    b.wait_for(
        "frames on the canvas and a number in the Q readout",
        "window.playground.framesDrawn >= 5 && /^[0-9]+\\.[0-9]+ ± [0-9]+\\.[0-9]+$/.test(document.getElementById('q').textContent)",
        Duration::from_secs(180),
    );
    // The canvas holds disks in the speed palette, not only the walls.
    let coloured = b.eval(
        "(() => { const c = document.getElementById('discharge'); const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; \
         let n = 0; for (let i = 0; i < d.length; i += 4) { const [r, g, bl] = [d[i], d[i+1], d[i+2]]; if (Math.max(r, g, bl) - Math.min(r, g, bl) > 60) n++; } return n; })()",
    );
    assert!(
        coloured.as_u64().unwrap() > 1000,
        "coloured pixels on the canvas: {coloured}"
    );
    let shot = b.call("Page.captureScreenshot", json!({ "format": "png" }));
    let png = base64::engine::general_purpose::STANDARD
        .decode(shot["data"].as_str().unwrap())
        .unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("playground.png");
    std::fs::write(&out, &png).unwrap();
    if let Ok(path) = std::env::var("BELTSIM_SCREENSHOT") {
        std::fs::write(&path, &png).unwrap();
    }
    eprintln!("screenshot: {}", out.display());
    let fps = b.eval("document.getElementById('fps').textContent");
    eprintln!("frames received in the last second (page readout): {fps}");
    // Let the run finish (or stop it), then look once more for errors.
    b.eval("document.getElementById('stop').click(), true");
    b.wait_for(
        "the run to end",
        "document.getElementById('run').disabled === false",
        minute,
    );
    edit_and_err(&mut b, &disks);
    set_field(&mut b, "barrier.aperture", "8");
    draw_a_wall(&mut b);
    assert!(
        b.js_errors.is_empty(),
        "the page logged errors: {:?}",
        b.js_errors
    );
}

fn set_field(b: &mut Browser, key: &str, value: &str) {
    b.eval(&format!(
        "(() => {{ const e = document.querySelector('[data-key=\"{key}\"]'); e.value = '{value}'; e.dispatchEvent(new Event('input')); return true; }})()"
    ));
}

/// An edit in the form reaches the JSON and the drawing; a bad value is shown next to its field.
fn edit_and_err(b: &mut Browser, disks: &str) {
    let minute = Duration::from_secs(60);
    let redraws = b
        .eval("window.playground.redrawMs.length")
        .as_u64()
        .unwrap();
    set_field(b, "barrier.obstacle_distance", "7.5");
    b.wait_for(
        "the edited distance in the JSON and a new drawing",
        &format!("JSON.parse(document.getElementById('json').value).barrier.obstacle_distance === 7.5 && window.playground.redrawMs.length > {redraws}"),
        minute,
    );
    let ms = b.eval("window.playground.redrawMs[window.playground.redrawMs.length - 1]");
    eprintln!("edit to redrawn geometry: {ms} ms ({disks} disks; 120 ms of it the page waiting for more typing)");
    set_field(b, "barrier.aperture", "40");
    b.wait_for(
        "the error next to the aperture field",
        "document.querySelector('[data-key=\"barrier.aperture\"]').parentElement.querySelector('.err').textContent.includes('barrier.aperture')",
        minute,
    );
}

/// Two real mouse clicks on the drawing, where it shows (-8 d, 9 d) and (-3 d, 11 d), make a wall
/// through those points (snapped to 0.25 d), in the JSON and drawn without an error.
fn draw_a_wall(b: &mut Browser) {
    let minute = Duration::from_secs(60);
    b.wait_for(
        "a valid drawing again",
        "document.querySelectorAll('.invalid').length === 0 && !document.getElementById('global-err').textContent",
        minute,
    );
    b.eval("document.getElementById('draw-wall').click(), true");
    for (x, y) in [(-8.0, 9.0), (-3.0, 11.0)] {
        // Where the drawing puts (x, y), in the page's CSS pixels.
        let at = b.eval(&format!(
            "(() => {{ const img = document.getElementById('drawing'); const r = img.getBoundingClientRect(); \
             const v = window.playgroundView(); \
             const px = v.left + ({x} - v.lo[0]) / (v.hi[0] - v.lo[0]) * v.width; \
             const py = v.top + (v.hi[1] - {y}) / (v.hi[1] - v.lo[1]) * v.height; \
             return [r.left + px * img.clientWidth / img.naturalWidth, r.top + py * img.clientHeight / img.naturalHeight]; }})()"
        ));
        let (cx, cy) = (at[0].as_f64().unwrap(), at[1].as_f64().unwrap());
        for kind in ["mousePressed", "mouseReleased"] {
            b.call(
                "Input.dispatchMouseEvent",
                json!({ "type": kind, "x": cx, "y": cy, "button": "left", "clickCount": 1 }),
            );
        }
    }
    b.wait_for(
        "the wall in the JSON and a drawing without error",
        "(() => { const c = JSON.parse(document.getElementById('json').value); const w = (c.barrier.extra || [])[0]; \
         return !!w && w.points.length === 2 && document.querySelectorAll('.invalid').length === 0 && !document.getElementById('walls-err').textContent; })()",
        minute,
    );
    let points =
        b.eval("JSON.parse(document.getElementById('json').value).barrier.extra[0].points");
    let expected = [[-8.0, 9.0], [-3.0, 11.0]];
    for (p, e) in points.as_array().unwrap().iter().zip(expected) {
        for k in 0..2 {
            // Snapped to 0.25 d; a pixel of the drawing is well under that.
            let got = p[k].as_f64().unwrap();
            assert!((got - e[k]).abs() <= 0.25, "clicked at {e:?}, got {p}");
        }
    }
}
