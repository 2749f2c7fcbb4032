//! The playground's JSON API against a real server on an ephemeral port: examples, validation
//! with the CLI's own error messages, the drawing, a live run read to its summary (the same
//! result as `run` gives for the same config, seed and engine), stopping, disconnecting, the
//! caps refusing politely; and the server's guards: timeouts on slow and silent clients, the cap
//! on connections, the Host, Origin and Content-Type checks, random run ids and JSON errors.

use crate::common;

use common::server::{read_answer, small_obstacle, wait_closed, Server};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::time::{Duration, Instant};

fn post(agent: &ureq::Agent, url: &str, body: &str) -> (u16, String) {
    let mut r = agent
        .post(url)
        .header("Content-Type", "application/json")
        .send(body)
        .expect("the server answers");
    let status = r.status().as_u16();
    (status, r.body_mut().read_to_string().expect("a text body"))
}

fn p(path: &std::path::Path) -> &str {
    path.to_str().expect("scratch paths are UTF-8")
}

fn json_of(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

/// One Server-Sent Event: its name and its data.
fn next_event(
    lines: &mut impl Iterator<Item = std::io::Result<String>>,
) -> Option<(String, Value)> {
    let (mut name, mut data) = (String::new(), String::new());
    for line in lines {
        let line = line.ok()?;
        if line.is_empty() {
            if !data.is_empty() {
                return Some((name, json_of(&data)));
            }
            continue;
        }
        if let Some(n) = line.strip_prefix("event: ").or(line.strip_prefix("event:")) {
            name = n.trim().into();
        } else if let Some(d) = line.strip_prefix("data: ").or(line.strip_prefix("data:")) {
            data.push_str(d);
        }
    }
    None
}

fn book(agent: &ureq::Agent, s: &Server, engine: &str, config: &Value) -> (u16, Value) {
    let (status, body) = post(
        agent,
        &format!("{}/api/runs", s.url),
        &json!({ "engine": engine, "config": config }).to_string(),
    );
    (status, json_of(&body))
}

fn events(agent: &ureq::Agent, s: &Server, id: &str) -> ureq::http::Response<ureq::Body> {
    agent
        .get(format!("{}/api/runs/{id}/events", s.url))
        .call()
        .expect("the event stream opens")
}

#[test]
fn examples_are_the_geometry_configs_and_validate_merges_them() {
    let s = Server::start(&[]);
    assert!(
        s.url.starts_with("http://127.0.0.1:"),
        "binds loopback by default: {}",
        s.url
    );
    let agent = Server::agent(Duration::from_secs(60));
    let mut r = agent.get(format!("{}/api/examples", s.url)).call().unwrap();
    let list = json_of(&r.body_mut().read_to_string().unwrap());
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/geometries");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert_eq!(
        list.as_array().unwrap().len(),
        files.len(),
        "one example per file of {}",
        dir.display()
    );
    for path in files {
        let name = path.file_stem().unwrap().to_str().unwrap();
        let ex = list.as_array().unwrap().iter().find(|e| e["name"] == name);
        let file: Value = json_of(&std::fs::read_to_string(&path).unwrap());
        assert_eq!(ex.map(|e| &e["config"]), Some(&file), "example {name}");
        let (status, body) = post(
            &agent,
            &format!("{}/api/validate", s.url),
            &file.to_string(),
        );
        assert_eq!(status, 200, "{name}: {body}");
        let merged = json_of(&body);
        let expected =
            beltsim::scenario::Scenario::from_json_str(&file.to_string(), name, &[]).unwrap();
        assert_eq!(
            merged["scenario"],
            serde_json::to_value(&expected).unwrap(),
            "{name}"
        );
        let v = &merged["view"];
        assert!(v["lo"][0].as_f64().unwrap() < v["hi"][0].as_f64().unwrap());
    }
}

/// A bad config gets a 422 whose message is exactly the CLI's `error:` line for the same file.
#[test]
fn bad_configs_get_the_cli_message_naming_the_key() {
    let s = Server::start(&[]);
    let agent = Server::agent(Duration::from_secs(60));
    let dir = common::scratch("serve-api");
    let cases = [
        (
            json!({ "barrier": { "aperture": 30.0 } }),
            "barrier.aperture",
        ),
        (json!({ "belt": { "speed": 1.0 } }), "belt"),
        (
            json!({ "barrier": { "kind": "custom", "extra": [{ "type": "polyline", "points": [[0.0, 3.0]] }],
                                 "outlets": [{ "name": "slot", "from": [-4.0, 0.0], "to": [4.0, 0.0] }] } }),
            "barrier.extra[0]",
        ),
    ];
    for (k, (config, key)) in cases.iter().enumerate() {
        let (status, body) = post(
            &agent,
            &format!("{}/api/validate", s.url),
            &config.to_string(),
        );
        assert_eq!(status, 422, "{body}");
        let message = json_of(&body)["error"].as_str().unwrap().to_string();
        assert!(message.contains(key), "{message} names {key}");
        let file = dir.join(format!("bad{k}.json"));
        std::fs::write(&file, config.to_string()).unwrap();
        let out = dir.join("x.svg");
        let (ok, _, stderr) = common::run_bin(&["render", p(&file), "--out", p(&out)]);
        assert!(!ok);
        assert_eq!(
            stderr.trim(),
            format!("error: {message}"),
            "the CLI says the same"
        );
        let (status, _) = post(
            &agent,
            &format!("{}/api/render", s.url),
            &config.to_string(),
        );
        assert_eq!(status, 422);
    }
    let (status, body) = post(&agent, &format!("{}/api/validate", s.url), "{ not json");
    assert_eq!(status, 422, "{body}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The drawing is the SVG `render` writes for the same config.
#[test]
fn render_is_the_svg_render_writes() {
    let s = Server::start(&[]);
    let agent = Server::agent(Duration::from_secs(60));
    let config = small_obstacle();
    let mut r = agent
        .post(format!("{}/api/render", s.url))
        .header("Content-Type", "application/json")
        .send(config.to_string())
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let ct = r
        .headers()
        .get("content-type")
        .unwrap()
        .to_str()
        .unwrap()
        .to_string();
    assert_eq!(ct, "image/svg+xml");
    let svg = r.body_mut().read_to_string().unwrap();
    let dir = common::scratch("serve-render");
    std::fs::write(dir.join("c.json"), config.to_string()).unwrap();
    let out = dir.join("c.svg");
    let (ok, _, stderr) = common::run_bin(&["render", p(&dir.join("c.json")), "--out", p(&out)]);
    assert!(ok, "{stderr}");
    assert_eq!(svg, std::fs::read_to_string(&out).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

/// A live run streams frames at about 20 per second and ends with the summary `run --json`
/// prints for the same config and engine (same seed, same engine: the same numbers).
#[test]
fn a_run_streams_frames_and_ends_with_the_cli_summary() {
    let s = Server::start(&[]);
    let agent = Server::agent(Duration::from_secs(300));
    let config = small_obstacle();
    let (status, booked) = book(&agent, &s, "reference", &config);
    assert_eq!(status, 201, "{booked}");
    let id = booked["id"].as_str().unwrap().to_string();
    let opened = Instant::now();
    let mut r = events(&agent, &s, &id);
    assert_eq!(r.status().as_u16(), 200);
    let mut lines = BufReader::new(r.body_mut().as_reader()).lines();
    let (name, start) = next_event(&mut lines).unwrap();
    assert_eq!(name, "start");
    assert_eq!(start["palette"].as_array().unwrap().len(), 16);
    let (mut frames, mut last_t, mut first_frame) = (0usize, -1.0, None);
    let mut crossing_times: Vec<f64> = Vec::new();
    let summary = loop {
        let (name, data) = next_event(&mut lines).expect("the stream ends with a summary");
        match name.as_str() {
            "status" => assert_eq!(data["phase"], "settling"),
            "frame" => {
                first_frame.get_or_insert_with(Instant::now);
                frames += 1;
                let t = data["t"].as_f64().unwrap();
                assert!(t > last_t, "frames in time order");
                last_t = t;
                let n = data["x"].as_array().unwrap().len();
                assert_eq!(data["y"].as_array().unwrap().len(), n);
                assert_eq!(data["level"].as_array().unwrap().len(), n);
                assert!(n <= 150);
                for c in data["new_crossings"].as_array().unwrap() {
                    crossing_times.push(c.as_f64().unwrap());
                }
                assert_eq!(
                    crossing_times.len(),
                    data["crossings"].as_u64().unwrap() as usize,
                    "no crossing lost or repeated"
                );
            }
            "summary" => break data,
            other => panic!("unexpected event {other}: {data}"),
        }
    };
    let discharge_wall = first_frame.unwrap().elapsed().as_secs_f64();
    // Thinned to one frame per 50 ms of wall time: never more than 20 per second (+1 for the first).
    assert!(
        frames as f64 <= 20.0 * discharge_wall + 2.0,
        "{frames} frames in {discharge_wall:.2} s"
    );
    assert!(frames >= 2, "{frames} frames");
    assert!(opened.elapsed() < Duration::from_secs(240));
    let dir = common::scratch("serve-run");
    std::fs::write(dir.join("c.json"), config.to_string()).unwrap();
    let config_file = dir.join("c.json");
    let (ok, stdout, stderr) =
        common::run_bin(&["run", p(&config_file), "--engine", "reference", "--json"]);
    assert!(ok, "{stderr}");
    let expected = json_of(stdout.trim());
    for key in [
        "flow_rate",
        "flow_rate_err",
        "p_belt_velocity",
        "exits",
        "steady_window",
        "stop",
        "settle_time",
    ] {
        assert_eq!(summary[key], expected[key], "summary key {key}");
    }
    // The same config again starts from the kept pack, and is the same run.
    let (_, booked) = book(&agent, &s, "reference", &config);
    let mut r = events(&agent, &s, booked["id"].as_str().unwrap());
    let mut lines = BufReader::new(r.body_mut().as_reader()).lines();
    let mut reused = false;
    let again = loop {
        let (name, data) = next_event(&mut lines).expect("the stream ends with a summary");
        match name.as_str() {
            "status" => reused |= data["phase"] == "pack reused",
            "summary" => break data,
            _ => {}
        }
    };
    assert!(reused, "the second run reuses the first one's pack");
    for key in [
        "flow_rate",
        "flow_rate_err",
        "p_belt_velocity",
        "exits",
        "steady_window",
        "settle_time",
    ] {
        assert_eq!(
            again[key], expected[key],
            "summary key {key} from the kept pack"
        );
    }
    // The page's plot is the run's own record: every crossing was sent, at its time.
    assert!(crossing_times.len() <= summary["exits"].as_u64().unwrap() as usize);
    assert!(crossing_times.windows(2).all(|w| w[0] <= w[1]));
    std::fs::remove_dir_all(&dir).ok();
}

fn long_run() -> Value {
    let mut c = small_obstacle();
    c["run"] = json!({ "max_crossings": null, "mode": "continuous", "max_time": 1000.0 });
    c
}

/// Sends DELETE for run `id` (204 expected), reads past the `skip` events still on their way and
/// returns the error of the `run_error` event the stream must end with.
fn delete_and_read_the_reason(
    agent: &ureq::Agent,
    s: &Server,
    id: &str,
    lines: &mut impl Iterator<Item = std::io::Result<String>>,
    skip: &str,
) -> String {
    let d = agent
        .delete(format!("{}/api/runs/{id}", s.url))
        .call()
        .unwrap();
    assert_eq!(d.status().as_u16(), 204);
    let (name, data) = loop {
        let (name, data) = next_event(lines).expect("the stream ends with the reason");
        if name != skip {
            break (name, data);
        }
    };
    assert_eq!(name, "run_error", "{data}");
    data["error"].as_str().unwrap().to_string()
}

/// DELETE stops a run: its stream ends with a `run_error` saying so, and its slot is free again.
#[test]
fn delete_stops_a_run_and_frees_its_slot() {
    let s = Server::start(&["--max-runs", "1"]);
    let agent = Server::agent(Duration::from_secs(300));
    let (status, booked) = book(&agent, &s, "reference", &long_run());
    assert_eq!(status, 201);
    let id = booked["id"].as_str().unwrap().to_string();
    let mut r = events(&agent, &s, &id);
    let mut lines = BufReader::new(r.body_mut().as_reader()).lines();
    while next_event(&mut lines).unwrap().0 != "frame" {}
    let second = agent
        .get(format!("{}/api/runs/{id}/events", s.url))
        .call()
        .unwrap();
    assert_eq!(second.status().as_u16(), 409, "a run has one watcher");
    let error = delete_and_read_the_reason(&agent, &s, &id, &mut lines, "frame");
    assert!(error.contains("stopped by the client"), "{error}");
    let d = agent
        .delete(format!("{}/api/runs/{id}", s.url))
        .call()
        .unwrap();
    assert_eq!(d.status().as_u16(), 404, "a finished run is gone");
    let (status, body) = book(&agent, &s, "rapier", &small_obstacle());
    assert_eq!(status, 201, "the slot is free again: {body}");
}

/// DELETE stops a run while it settles too: a pack that never settles (a kinetic-energy threshold
/// of 1e-300 m g d, a settling time limit of 1e6 sqrt(d/g)) would otherwise hold its slot for hours; the
/// settling polls the stop request every 0.1 sqrt(d/g), well inside the 60 s read timeout.
#[test]
fn delete_stops_a_run_while_it_settles() {
    let s = Server::start(&["--max-runs", "1"]);
    let agent = Server::agent(Duration::from_secs(60));
    let mut c = long_run();
    c["settle"] = json!({ "kinetic_energy": 1e-300, "max_time": 1e6 });
    let (status, booked) = book(&agent, &s, "reference", &c);
    assert_eq!(status, 201, "{booked}");
    let id = booked["id"].as_str().unwrap().to_string();
    let mut r = events(&agent, &s, &id);
    let mut lines = BufReader::new(r.body_mut().as_reader()).lines();
    loop {
        let (name, data) = next_event(&mut lines).expect("a settling status");
        if name == "status" && data["phase"] == "settling" {
            break;
        }
    }
    let error = delete_and_read_the_reason(&agent, &s, &id, &mut lines, "status");
    assert!(error.contains("while settling"), "{error}");
    let (status, body) = book(&agent, &s, "reference", &small_obstacle());
    assert_eq!(status, 201, "the slot is free again: {body}");
}

/// A client that goes away stops its run: with one run allowed, a new one is accepted again.
#[test]
fn a_disconnected_client_stops_its_run() {
    let s = Server::start(&["--max-runs", "1"]);
    let agent = Server::agent(Duration::from_secs(300));
    let (_, booked) = book(&agent, &s, "reference", &long_run());
    let id = booked["id"].as_str().unwrap().to_string();
    {
        let mut r = events(&agent, &s, &id);
        let mut lines = BufReader::new(r.body_mut().as_reader()).lines();
        while next_event(&mut lines).unwrap().0 != "frame" {}
    } // the response is dropped: the connection closes
      // The run would go on for 1000 sqrt(d/g) (minutes); its slot frees only when it stops.
    let t0 = Instant::now();
    loop {
        let (status, body) = book(&agent, &s, "reference", &small_obstacle());
        if status == 201 {
            break;
        }
        assert_eq!(status, 429, "{body}");
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "the run did not stop after its client left"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The caps: disks per run (422 naming disks.count), runs at once (429), body size (413), unknown
/// runs (404), unknown engines (422).
#[test]
fn the_caps_refuse_politely() {
    let s = Server::start(&[
        "--max-runs",
        "1",
        "--max-disks",
        "500",
        "--max-body",
        "4096",
    ]);
    let agent = Server::agent(Duration::from_secs(60));
    let mut big = small_obstacle();
    big["disks"]["count"] = json!(501);
    let (status, body) = book(&agent, &s, "reference", &big);
    assert_eq!(status, 422);
    let m = body["error"].as_str().unwrap();
    assert!(
        m.contains("`disks.count` = 501") && m.contains("500"),
        "{m}"
    );
    let (status, _) = post(&agent, &format!("{}/api/render", s.url), &big.to_string());
    assert_eq!(status, 422, "a drawing places the disks too");
    let (status, body) = book(&agent, &s, "lammps", &small_obstacle());
    assert_eq!(status, 422);
    assert!(
        body["error"].as_str().unwrap().contains("`engine`"),
        "{body}"
    );
    let (status, _) = book(&agent, &s, "reference", &small_obstacle());
    assert_eq!(status, 201);
    let (status, body) = book(&agent, &s, "reference", &small_obstacle());
    assert_eq!(status, 429);
    assert!(
        body["error"].as_str().unwrap().contains("--max-runs = 1"),
        "{body}"
    );
    let huge = json!({ "barrier": { "extra": vec![json!({"type": "segment", "from": [0.0, 5.0], "to": [1.0, 5.0]}); 200] } });
    let (status, body) = post(
        &agent,
        &format!("{}/api/validate", s.url),
        &huge.to_string(),
    );
    assert_eq!(status, 413);
    assert!(
        json_of(&body)["error"]
            .as_str()
            .unwrap()
            .contains("4096 bytes"),
        "{body}"
    );
    let r = agent
        .get(format!("{}/api/runs/999/events", s.url))
        .call()
        .unwrap();
    assert_eq!(r.status().as_u16(), 404);
    let mut page = agent.get(format!("{}/", s.url)).call().unwrap();
    let mut html = String::new();
    page.body_mut()
        .as_reader()
        .read_to_string(&mut html)
        .unwrap();
    assert!(html.contains("<script src=\"/app.js\">"));
}

/// The short timeouts the guard tests run with [s] (the defaults are 10 and 30 s).
const IDLE: f64 = 1.0;
const READ: f64 = 1.5;
/// What a timer may lag on a busy machine before the test calls it late [s].
const LATE: f64 = 1.0;

fn with_timeouts(more: &[&str]) -> Server {
    let (idle, read) = (IDLE.to_string(), READ.to_string());
    let mut args = vec!["--idle-timeout", &idle, "--read-timeout", &read];
    args.extend_from_slice(more);
    Server::start(&args)
}

fn secs(s: f64) -> Duration {
    Duration::from_secs_f64(s)
}

/// A client that sends a request's head and half its body, then nothing: 408 with a JSON error
/// naming the read timeout, at the read timeout (not before, and not more than LATE after), and
/// the connection closed.
#[test]
fn a_body_sent_in_half_gets_408_at_the_read_timeout() {
    let s = with_timeouts(&[]);
    let mut c = s.connect();
    let head = format!(
        "POST /api/validate HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\n\
         Content-Length: 100\r\n\r\n",
        s.addr()
    );
    let t0 = Instant::now();
    c.write_all(head.as_bytes()).unwrap();
    c.write_all(br#"{"disks": {"count""#).unwrap();
    let a = read_answer(&mut c, secs(READ + LATE));
    let answered = t0.elapsed().as_secs_f64();
    assert_eq!(a.status, 408, "{}", a.body);
    let error = a.error();
    assert!(
        error.contains(&format!("read timeout of {READ} s")),
        "{error}"
    );
    assert!(
        (READ..=READ + LATE).contains(&answered),
        "answered after {answered:.2} s, read timeout {READ} s"
    );
    wait_closed(&mut c, secs(LATE));
}

/// A connection that sends nothing is closed at the idle timeout; so is one left open after an
/// answer (keep-alive).
#[test]
fn a_silent_connection_is_closed_at_the_idle_timeout() {
    let s = with_timeouts(&[]);
    let t0 = Instant::now();
    let mut c = s.connect();
    wait_closed(&mut c, secs(IDLE + LATE));
    let closed = t0.elapsed().as_secs_f64();
    assert!(
        closed >= IDLE,
        "closed after {closed:.2} s, idle timeout {IDLE} s"
    );

    let mut c = s.connect();
    let get = format!("GET /api/examples HTTP/1.1\r\nHost: {}\r\n\r\n", s.addr());
    c.write_all(get.as_bytes()).unwrap();
    assert_eq!(read_answer(&mut c, secs(10.0)).status, 200);
    let t0 = Instant::now();
    wait_closed(&mut c, secs(IDLE + LATE));
    let closed = t0.elapsed().as_secs_f64();
    assert!(
        closed >= IDLE - 0.1,
        "closed {closed:.2} s after its answer, idle timeout {IDLE} s"
    );
}

/// With CAP connections open and silent, one more is not answered until the idle timeout has
/// closed them; then it is, and the server answers at once again.
#[test]
fn connections_past_the_cap_wait_for_a_free_slot() {
    const CAP: usize = 3;
    let s = with_timeouts(&["--max-connections", &CAP.to_string()]);
    let t0 = Instant::now();
    let mut silent: Vec<_> = (0..CAP).map(|_| s.connect()).collect();
    let mut extra = s.connect();
    let get = format!(
        "GET /api/examples HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n",
        s.addr()
    );
    extra.write_all(get.as_bytes()).unwrap();
    let a = read_answer(&mut extra, secs(IDLE + LATE));
    let answered = t0.elapsed().as_secs_f64();
    assert_eq!(a.status, 200);
    assert!(
        answered >= IDLE,
        "the connection past the cap of {CAP} was answered after {answered:.2} s, before the \
         idle timeout ({IDLE} s) freed a slot"
    );
    for c in &mut silent {
        wait_closed(c, secs(LATE));
    }
    let t1 = Instant::now();
    assert_eq!(s.request("GET", "/api/examples", &[], "").status, 200);
    assert!(t1.elapsed() < secs(LATE), "{:?}", t1.elapsed());
}

/// A run's event stream is a long answer: neither timeout cuts it. Read for three times the
/// longer one, frames still come; then DELETE ends it as usual.
#[test]
fn an_event_stream_outlives_both_timeouts() {
    let s = with_timeouts(&["--max-runs", "1"]);
    let agent = Server::agent(Duration::from_secs(60));
    let (status, booked) = book(&agent, &s, "reference", &long_run());
    assert_eq!(status, 201, "{booked}");
    let id = booked["id"].as_str().unwrap().to_string();
    let mut r = events(&agent, &s, &id);
    let mut lines = BufReader::new(r.body_mut().as_reader()).lines();
    while next_event(&mut lines).unwrap().0 != "frame" {}
    let t0 = Instant::now();
    let span = secs(3.0 * IDLE.max(READ));
    while t0.elapsed() < span {
        let (name, data) = next_event(&mut lines).expect("the stream goes on");
        assert_eq!(name, "frame", "{data}");
    }
    let error = delete_and_read_the_reason(&agent, &s, &id, &mut lines, "frame");
    assert!(error.contains("stopped by the client"), "{error}");
}

/// A request addressed to another host (a page's own name made to resolve to 127.0.0.1: DNS
/// rebinding) gets 421 with a JSON error naming the Host; the server's own names are answered.
#[test]
fn a_foreign_host_gets_421() {
    let s = Server::start(&[]);
    let port = s.addr().rsplit(':').next().unwrap().to_string();
    let foreign = [
        format!("evil.example:{port}"),
        "evil.example".to_string(),
        format!("127.0.0.1.evil.example:{port}"),
        "127.0.0.1:1".to_string(),
    ];
    for host in &foreign {
        for (method, path, body) in [
            ("GET", "/api/examples", ""),
            ("POST", "/api/runs", r#"{"engine": "reference"}"#),
        ] {
            let headers = [
                ("Host", host.as_str()),
                ("Content-Type", "application/json"),
            ];
            let a = s.request(method, path, &headers, body);
            assert_eq!(a.status, 421, "Host {host}: {}", a.body);
            assert!(
                a.error().contains(&format!("Host \"{host}\"")),
                "{}",
                a.body
            );
        }
    }
    for host in [
        format!("127.0.0.1:{port}"),
        format!("localhost:{port}"),
        format!("LocalHost:{port}"),
        format!("[::1]:{port}"),
    ] {
        let a = s.request("GET", "/api/examples", &[("Host", host.as_str())], "");
        assert_eq!(a.status, 200, "Host {host}: {}", a.body);
    }
    let a = s.request_text("GET /api/examples HTTP/1.1\r\nConnection: close\r\n\r\n");
    assert_eq!(a.status, 400);
    assert!(a.error().contains("no Host header"), "{}", a.body);
}

/// POST and DELETE from another page's origin, or that the browser says come from another site,
/// get 403 with a JSON error naming the origin; from the page's own origin they go through.
#[test]
fn a_foreign_origin_gets_403() {
    let s = Server::start(&["--max-runs", "1"]);
    let port = s.addr().rsplit(':').next().unwrap().to_string();
    let body = json!({ "engine": "reference", "config": small_obstacle() }).to_string();
    let json_type = ("Content-Type", "application/json");
    let other_port = format!("http://127.0.0.1:{}", port.parse::<u16>().unwrap() ^ 1);
    for origin in [
        "http://evil.example",
        "null",
        &other_port,
        &format!("https://{}", s.addr()),
    ] {
        let a = s.request("POST", "/api/runs", &[json_type, ("Origin", origin)], &body);
        assert_eq!(a.status, 403, "Origin {origin}: {}", a.body);
        assert!(
            a.error().contains(&format!("origin \"{origin}\"")),
            "{}",
            a.body
        );
    }
    for site in ["cross-site", "same-site"] {
        let a = s.request(
            "POST",
            "/api/runs",
            &[json_type, ("Sec-Fetch-Site", site)],
            &body,
        );
        assert_eq!(a.status, 403, "Sec-Fetch-Site {site}: {}", a.body);
        assert!(a.error().contains(site), "{}", a.body);
    }
    let own = [
        json_type,
        ("Origin", &format!("http://localhost:{port}")),
        ("Sec-Fetch-Site", "same-origin"),
    ];
    let a = s.request("POST", "/api/runs", &own, &body);
    assert_eq!(a.status, 201, "the page's own origin books: {}", a.body);
    let id = json_of(&a.body)["id"].as_str().unwrap().to_string();
    let path = format!("/api/runs/{id}");
    let a = s.request("DELETE", &path, &[("Origin", "http://evil.example")], "");
    assert_eq!(a.status, 403, "{}", a.body);
    let a = s.request(
        "DELETE",
        &path,
        &[("Origin", &format!("http://{}", s.addr()))],
        "",
    );
    assert_eq!(
        a.status, 204,
        "the foreign DELETE stopped nothing: {}",
        a.body
    );
}

/// The CSRF "simple request": a page's cross-origin POST of JSON as text/plain (or as a form),
/// which a browser sends without asking. Refused with its Origin (403) and, from a browser that
/// sends no Origin, for its type (415); nothing is booked, and the one slot stays free.
#[test]
fn a_cross_origin_text_plain_post_books_nothing() {
    let s = Server::start(&["--max-runs", "1"]);
    let body = json!({ "engine": "reference", "config": small_obstacle() }).to_string();
    let plain = ("Content-Type", "text/plain;charset=UTF-8");
    let a = s.request(
        "POST",
        "/api/runs",
        &[plain, ("Origin", "http://evil.example")],
        &body,
    );
    assert_eq!(a.status, 403, "{}", a.body);
    for ct in [
        Some("text/plain;charset=UTF-8"),
        Some("application/x-www-form-urlencoded"),
        Some("multipart/form-data; boundary=x"),
        None,
    ] {
        let headers: Vec<_> = ct.map(|c| ("Content-Type", c)).into_iter().collect();
        for path in ["/api/runs", "/api/validate", "/api/render"] {
            let a = s.request("POST", path, &headers, &body);
            assert_eq!(a.status, 415, "{path} as {ct:?}: {}", a.body);
            assert!(a.error().contains("application/json"), "{}", a.body);
        }
    }
    let json_type = [("Content-Type", "application/json; charset=utf-8")];
    let a = s.request("POST", "/api/runs", &json_type, &body);
    assert_eq!(a.status, 201, "the slot is free: {}", a.body);
    let a = s.request("POST", "/api/runs", &json_type, &body);
    assert_eq!(a.status, 429, "and now taken: {}", a.body);
}

/// Run ids are 128 random bits: 32 hex digits, two of them differing before their last digit; a
/// made-up id is unknown (404, JSON).
#[test]
fn run_ids_are_random_hex() {
    let s = Server::start(&[]);
    let agent = Server::agent(Duration::from_secs(60));
    let ids: Vec<String> = (0..2)
        .map(|_| {
            let (status, booked) = book(&agent, &s, "reference", &small_obstacle());
            assert_eq!(status, 201, "{booked}");
            booked["id"].as_str().unwrap().to_string()
        })
        .collect();
    for id in &ids {
        assert_eq!(id.len(), 32, "{id}");
        assert!(
            id.chars()
                .all(|c| c.is_ascii_hexdigit() && !c.is_ascii_uppercase()),
            "{id}"
        );
    }
    assert_ne!(
        ids[0][..31],
        ids[1][..31],
        "{ids:?} differ only in their last digit"
    );
    let mut guess = ids[1].clone();
    let last = guess.pop().unwrap();
    guess.push(if last == '0' { '1' } else { '0' });
    let a = s.request("GET", &format!("/api/runs/{guess}/events"), &[], "");
    assert_eq!(a.status, 404, "{}", a.body);
    assert!(a.error().contains(&guess), "{}", a.body);
}

/// Unknown paths (404) and methods (405, with Allow) get JSON errors naming what was asked.
#[test]
fn unknown_paths_and_methods_get_json_errors() {
    let s = Server::start(&[]);
    let a = s.request("GET", "/nope", &[], "");
    assert_eq!(a.status, 404);
    assert!(a.error().contains("GET /nope"), "{}", a.body);
    let json_type = [("Content-Type", "application/json")];
    for (method, path, allowed) in [
        ("POST", "/api/examples", "GET"),
        ("GET", "/api/runs", "POST"),
        ("PUT", "/api/runs/0123", "DELETE"),
        ("DELETE", "/api/validate", "POST"),
    ] {
        let a = s.request(method, path, &json_type, "{}");
        assert_eq!(a.status, 405, "{method} {path}: {}", a.body);
        assert!(a.header("allow").unwrap().contains(allowed));
        let error = a.error();
        assert!(
            error.contains(&format!("method {method} is not allowed on {path}"))
                && error.contains(allowed),
            "{error}"
        );
    }
}
