//! A `beltsim-rapier serve` of this build on an ephemeral loopback port, for the API and browser
//! tests; killed when dropped.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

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

    /// `127.0.0.1:PORT`: the address, and the Host the server expects.
    pub fn addr(&self) -> &str {
        self.url.strip_prefix("http://").expect("the URL is http")
    }

    /// A raw connection, for what an HTTP client would not send (a half body, a foreign Host).
    pub fn connect(&self) -> TcpStream {
        TcpStream::connect(self.addr()).expect("the server accepts connections")
    }

    /// Sends `method path` with `headers` (and the server's own Host unless one is among them)
    /// and `body`, on a connection of its own, and reads the answer.
    pub fn request(
        &self,
        method: &str,
        path: &str,
        headers: &[(&str, &str)],
        body: &str,
    ) -> Answer {
        let mut text = format!("{method} {path} HTTP/1.1\r\nConnection: close\r\n");
        if !headers.iter().any(|(k, _)| k.eq_ignore_ascii_case("host")) {
            text += &format!("Host: {}\r\n", self.addr());
        }
        for (k, v) in headers {
            text += &format!("{k}: {v}\r\n");
        }
        if !body.is_empty() {
            text += &format!("Content-Length: {}\r\n", body.len());
        }
        self.request_text(&(text + "\r\n" + body))
    }

    /// Sends `text` as it is on a connection of its own and reads the answer.
    pub fn request_text(&self, text: &str) -> Answer {
        let mut c = self.connect();
        c.write_all(text.as_bytes())
            .expect("the server reads the request");
        read_answer(&mut c, Duration::from_secs(60))
    }

    pub fn agent(timeout: Duration) -> ureq::Agent {
        ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(timeout))
            .build()
            .into()
    }
}

/// One answer read off a raw connection.
pub struct Answer {
    pub status: u16,
    /// The header lines, names in lower case.
    pub headers: Vec<(String, String)>,
    pub body: String,
}

impl Answer {
    pub fn header(&self, name: &str) -> Option<&str> {
        let mut found = self.headers.iter().filter(|(k, _)| k == name);
        found.next().map(|(_, v)| v.as_str())
    }

    /// The message of a JSON error answer; fails if the answer is not one.
    pub fn error(&self) -> String {
        assert_eq!(
            self.header("content-type"),
            Some("application/json"),
            "a {} answer is JSON: {:?}",
            self.status,
            self.body
        );
        let v: serde_json::Value = serde_json::from_str(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.body));
        v["error"]
            .as_str()
            .unwrap_or_else(|| panic!("no \"error\" in {}", self.body))
            .to_string()
    }
}

/// Reads one answer (its head, and a body of its Content-Length) off `c`, failing if it has not
/// come within `within`.
pub fn read_answer(c: &mut TcpStream, within: Duration) -> Answer {
    c.set_read_timeout(Some(within)).unwrap();
    let mut data = Vec::new();
    let mut buf = [0u8; 4096];
    let end = loop {
        if let Some(i) = data.windows(4).position(|w| w == b"\r\n\r\n") {
            break i;
        }
        let n = c
            .read(&mut buf)
            .unwrap_or_else(|e| panic!("no answer within {within:?}: {e}"));
        assert!(n > 0, "the connection closed before an answer: {data:?}");
        data.extend_from_slice(&buf[..n]);
    };
    let head = String::from_utf8(data[..end].to_vec()).expect("the head is text");
    let mut lines = head.split("\r\n");
    let status_line = lines.next().unwrap();
    let status = status_line
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("not a status line: {status_line:?}"));
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let length: usize = headers
        .iter()
        .find(|(k, _)| k == "content-length")
        .map_or(0, |(_, v)| v.parse().expect("a Content-Length is a number"));
    let mut body = data[end + 4..].to_vec();
    while body.len() < length {
        let n = c
            .read(&mut buf)
            .unwrap_or_else(|e| panic!("no whole body within {within:?}: {e}"));
        assert!(n > 0, "the connection closed inside the body");
        body.extend_from_slice(&buf[..n]);
    }
    let body = String::from_utf8(body).expect("the body is text");
    Answer {
        status,
        headers,
        body,
    }
}

/// Waits until the server closes `c` (reading and dropping anything it sends first), failing if it
/// is still open after `within`.
pub fn wait_closed(c: &mut TcpStream, within: Duration) {
    let t0 = Instant::now();
    let mut buf = [0u8; 4096];
    loop {
        let left = within.saturating_sub(t0.elapsed());
        assert!(
            !left.is_zero(),
            "the connection is still open after {within:?}"
        );
        c.set_read_timeout(Some(left)).unwrap();
        match c.read(&mut buf) {
            Ok(0) => return,
            Ok(_) => continue,
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => return,
            Err(e) => panic!("the connection is still open after {within:?} ({e})"),
        }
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
