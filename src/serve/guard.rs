//! What every request passes before its handler, and every error answer after it.
//!
//! Any web page the user visits can send requests to the playground: its browser will. Three
//! checks keep such a page from booking or stopping runs:
//! - the Host header must be the server's own address (127.0.0.1, localhost, [::1] with its port,
//!   or the address given to --host): a page that has made a name of its own resolve to 127.0.0.1
//!   (DNS rebinding) is refused with 421;
//! - a state-changing request (POST, PUT, PATCH, DELETE) from a browser must come from the
//!   playground's own page: an `Origin` header, when there is one, must be the server's own, and
//!   `Sec-Fetch-Site` must not say another site (403);
//! - a POST, PUT or PATCH must be `Content-Type: application/json` (415): a browser sends a
//!   cross-origin request without asking the server first only with a form's or plain text's type,
//!   so a JSON type leaves no such "simple request" through, even from a browser that sends
//!   neither header above.
//!
//! Errors that axum answers with an empty body (405, and any other) get a JSON one like the
//! handlers' own, `{"error": message}`.

use super::api::ApiError;
use axum::body::Body;
use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

/// The address the server listens on, which requests must name.
pub struct Own {
    pub bound: SocketAddr,
}

impl Own {
    /// Whether `authority` (a Host header, or the host and port of an Origin) names this server.
    /// A server bound to every address (0.0.0.0) answers any IP address, but no other name than
    /// localhost: a rebinding page can only use a name.
    fn is_own(&self, authority: &str) -> bool {
        let Ok(a) = authority.parse::<axum::http::uri::Authority>() else {
            return false;
        };
        if a.as_str().contains('@') || a.port_u16().unwrap_or(80) != self.bound.port() {
            return false;
        }
        let host = a.host().trim_start_matches('[').trim_end_matches(']');
        let ip = self.bound.ip();
        if host.eq_ignore_ascii_case("localhost") {
            return ip.is_loopback() || ip.is_unspecified();
        }
        match host.parse::<IpAddr>() {
            Ok(_) if ip.is_unspecified() => true,
            Ok(h) if ip.is_loopback() => h.is_loopback(),
            Ok(h) => h == ip,
            Err(_) => false,
        }
    }

    /// The server's own origin, as the error messages give it.
    fn origin(&self) -> String {
        let port = self.bound.port();
        if self.bound.ip().is_loopback() {
            format!("http://{} or http://localhost:{port}", self.bound)
        } else if self.bound.ip().is_unspecified() {
            format!("http://<an address of this machine>:{port}")
        } else {
            format!("http://{}", self.bound)
        }
    }

    fn check(&self, method: &Method, headers: &HeaderMap) -> Result<(), ApiError> {
        let Some(host) = headers.get(header::HOST) else {
            return Err(ApiError::new(
                StatusCode::BAD_REQUEST,
                "the request has no Host header: the playground answers only requests that name it",
            ));
        };
        let host = host.to_str().unwrap_or("(not text)");
        if !self.is_own(host) {
            return Err(ApiError::new(
                StatusCode::MISDIRECTED_REQUEST,
                format!(
                    "Host {host:?} is not this server: the playground answers only requests \
                     addressed to it ({}), so that no web page can reach it under a name of its \
                     own (DNS rebinding)",
                    self.origin()
                ),
            ));
        }
        let changes_state = [Method::POST, Method::PUT, Method::PATCH, Method::DELETE];
        if !changes_state.contains(method) {
            return Ok(());
        }
        let refused = |why: String| {
            ApiError::new(
                StatusCode::FORBIDDEN,
                format!(
                    "{method} refused: {why}; only the playground's own page ({}) may send it",
                    self.origin()
                ),
            )
        };
        if let Some(site) = headers.get("sec-fetch-site") {
            let site = site.to_str().unwrap_or("(not text)");
            if site.eq_ignore_ascii_case("cross-site") || site.eq_ignore_ascii_case("same-site") {
                return Err(refused(format!(
                    "the browser says it comes from another page (Sec-Fetch-Site: {site})"
                )));
            }
        }
        if let Some(origin) = headers.get(header::ORIGIN) {
            let origin = origin.to_str().unwrap_or("(not text)");
            let own = origin
                .strip_prefix("http://")
                .is_some_and(|authority| self.is_own(authority));
            if !own {
                return Err(refused(format!(
                    "it comes from the page of origin {origin:?}"
                )));
            }
        }
        if method != Method::DELETE {
            check_json(headers)?;
        }
        Ok(())
    }
}

/// Refuses a body that does not say it is JSON.
fn check_json(headers: &HeaderMap) -> Result<(), ApiError> {
    let unsupported = |what: String| {
        ApiError::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            format!("{what}: the API takes JSON; send Content-Type: application/json"),
        )
    };
    let Some(ct) = headers.get(header::CONTENT_TYPE) else {
        return Err(unsupported("the request has no Content-Type".into()));
    };
    let text = ct.to_str().unwrap_or("(not text)");
    let media = text.split(';').next().unwrap_or("").trim();
    if !media.eq_ignore_ascii_case("application/json") {
        return Err(unsupported(format!("Content-Type {text:?}")));
    }
    Ok(())
}

/// The checks before the handler, and a JSON body for an error answer that has none after it.
pub async fn guard(State(own): State<Arc<Own>>, request: Request, next: Next) -> Response {
    if let Err(e) = own.check(request.method(), request.headers()) {
        return e.into_response();
    }
    let method = request.method().clone();
    let path = request.uri().path().to_string();
    let response = next.run(request).await;
    let is_error = response.status().is_client_error() || response.status().is_server_error();
    if !is_error || response.headers().contains_key(header::CONTENT_TYPE) {
        return response;
    }
    explain(response, &method, &path)
}

/// Replaces the empty body of an error answer by `{"error": message}`, keeping its headers (the
/// `Allow` of a 405).
fn explain(response: Response, method: &Method, path: &str) -> Response {
    let (mut parts, _) = response.into_parts();
    let message = if parts.status == StatusCode::METHOD_NOT_ALLOWED {
        let allowed = parts
            .headers
            .get(header::ALLOW)
            .and_then(|a| a.to_str().ok())
            .unwrap_or("")
            .replace(',', ", ");
        format!("method {method} is not allowed on {path}; it takes {allowed}")
    } else {
        format!(
            "{} ({method} {path})",
            parts.status.canonical_reason().unwrap_or("error")
        )
    };
    let body = serde_json::json!({ "error": message }).to_string();
    parts.headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, Body::from(body))
}

/// Any path the playground does not serve.
pub async fn not_found(method: Method, uri: axum::http::Uri) -> ApiError {
    ApiError::new(
        StatusCode::NOT_FOUND,
        format!(
            "nothing at {method} {}: the playground serves /, /app.js, /style.css and \
             /api/examples, /api/validate, /api/render, /api/runs",
            uri.path()
        ),
    )
}
