//! A client for OpenAI-compatible chat-completions endpoints (OpenAI, vLLM, llama.cpp server,
//! Ollama): one response-time limit per attempt, structured output with the JSON Schema where
//! the endpoint accepts it, and bounded retries with backoff on transient failures.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// The paper's response-time limit.
pub const RESPONSE_LIMIT: Duration = Duration::from_secs(180);
/// Largest reply body read (bytes): a topology is a few kilobytes.
const BODY_LIMIT: u64 = 4 << 20;

/// One chat message.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Message {
    /// `system`, `user` or `assistant`.
    pub role: String,
    /// Its text.
    pub content: String,
}

impl Message {
    /// A message with a role.
    pub fn new(role: &str, content: impl Into<String>) -> Self {
        Message {
            role: role.into(),
            content: content.into(),
        }
    }
}

/// What is sent to the model.
#[derive(Clone, Debug, PartialEq)]
pub struct ChatRequest {
    /// The conversation so far.
    pub messages: Vec<Message>,
    /// The JSON Schema the reply must follow, for endpoints with structured output.
    pub schema: Option<Value>,
}

/// A model's reply.
#[derive(Clone, Debug, PartialEq)]
pub struct Reply {
    /// The assistant message's text.
    pub content: String,
    /// Whether the endpoint enforced the schema.
    pub structured: bool,
    /// HTTP attempts made (1 without retries).
    pub attempts: u32,
    /// Time from the first request to the reply.
    pub latency: Duration,
}

/// Why a call produced no reply.
#[derive(Clone, Debug, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum CallError {
    /// No response within the limit.
    #[error("no response within {seconds:.0} s")]
    Timeout {
        /// The limit (s).
        seconds: f64,
    },
    /// The endpoint answered with an error status.
    #[error("the endpoint answered HTTP {status}: {body}")]
    Status {
        /// HTTP status.
        status: u16,
        /// Start of the response body.
        body: String,
    },
    /// The endpoint could not be reached or the connection failed.
    #[error("cannot reach the endpoint: {message}")]
    Transport {
        /// What failed.
        message: String,
    },
    /// The response is not a chat completion with a text message.
    #[error("the endpoint's response is not a chat completion: {message}")]
    Malformed {
        /// What is missing.
        message: String,
    },
    /// A replayed log has no record of this request.
    #[error("the log has no response recorded for this request")]
    NotRecorded,
}

impl CallError {
    /// Worth retrying: rate limits, server overload, dropped connections.
    fn transient(&self) -> bool {
        match self {
            CallError::Status { status, .. } => matches!(status, 408 | 429 | 500 | 502 | 503 | 504),
            CallError::Transport { .. } => true,
            _ => false,
        }
    }

    /// Short outcome label for logs and tables.
    pub fn label(&self) -> &'static str {
        match self {
            CallError::Timeout { .. } => "timeout",
            CallError::Status { .. } => "http-error",
            CallError::Transport { .. } => "transport-error",
            CallError::Malformed { .. } => "malformed-response",
            CallError::NotRecorded => "not-recorded",
        }
    }
}

/// A language model that answers chat requests.
pub trait ChatModel: Sync {
    /// The model's name, as recorded in logs.
    fn name(&self) -> &str;
    /// Where it is served, as recorded in logs.
    fn endpoint(&self) -> &str;
    /// Sends one request.
    fn complete(&self, request: &ChatRequest) -> Result<Reply, CallError>;
}

/// Whether to ask for schema-constrained output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Structured {
    /// Ask for it; if the endpoint refuses the request parameter, ask again without it and
    /// keep extracting JSON from plain text for the rest of the session.
    Auto,
    /// Always ask; an endpoint that refuses it fails the call.
    Always,
    /// Never ask; extract JSON from plain text.
    Never,
}

/// Where and how to reach a model.
#[derive(Clone, Debug)]
pub struct Endpoint {
    /// Base URL up to `/v1` (e.g. `https://api.openai.com/v1`, `http://localhost:11434/v1`).
    pub base_url: String,
    /// Model name.
    pub model: String,
    /// Bearer token, when the endpoint needs one.
    pub api_key: Option<String>,
    /// Response-time limit of one attempt.
    pub timeout: Duration,
    /// Retries after a transient failure.
    pub retries: u32,
    /// Wait before the first retry; doubled for each further one.
    pub backoff: Duration,
    /// Structured output.
    pub structured: Structured,
}

/// Environment variable with the base URL.
pub const ENV_BASE_URL: &str = "TASKMAP_LLM_BASE_URL";
/// Environment variable with the model name.
pub const ENV_MODEL: &str = "TASKMAP_LLM_MODEL";
/// Environment variable with the key (`OPENAI_API_KEY` is read when it is unset).
pub const ENV_API_KEY: &str = "TASKMAP_LLM_API_KEY";

impl Endpoint {
    /// An endpoint from flags, falling back to the environment; the key only ever comes from
    /// the environment, so it never appears in a command line or a log.
    pub fn from_env(base_url: Option<String>, model: Option<String>) -> Result<Endpoint, String> {
        let var = |k: &str| std::env::var(k).ok().filter(|v| !v.trim().is_empty());
        let base_url = base_url
            .or_else(|| var(ENV_BASE_URL))
            .unwrap_or_else(|| "https://api.openai.com/v1".into());
        if !(base_url.starts_with("http://") || base_url.starts_with("https://")) {
            return Err(format!(
                "endpoint `{base_url}` is not an http:// or https:// URL"
            ));
        }
        let model = model
            .or_else(|| var(ENV_MODEL))
            .ok_or_else(|| format!("no model: pass --model or set {ENV_MODEL}"))?;
        Ok(Endpoint {
            base_url: base_url.trim_end_matches('/').to_string(),
            model,
            api_key: var(ENV_API_KEY).or_else(|| var("OPENAI_API_KEY")),
            timeout: RESPONSE_LIMIT,
            retries: 3,
            backoff: Duration::from_secs(1),
            structured: Structured::Auto,
        })
    }
}

/// An OpenAI-compatible chat-completions endpoint over HTTP.
pub struct HttpModel {
    endpoint: Endpoint,
    agent: ureq::Agent,
    structured_refused: AtomicBool,
}

impl HttpModel {
    /// A client for an endpoint; HTTPS trusts the Mozilla roots (webpki-roots).
    pub fn new(endpoint: Endpoint) -> Self {
        Self::trusting(endpoint, ureq::tls::RootCerts::WebPki)
    }

    /// A client whose HTTPS trusts `roots` (a test's own authority).
    fn trusting(endpoint: Endpoint, roots: ureq::tls::RootCerts) -> Self {
        // ureq is built without its default cryptography (aws-lc-rs, whose C library takes a
        // minute and a half to compile), so rustls is given ring's.
        #[allow(
            deprecated,
            reason = "ring offers no post-quantum key exchange, only the classical X25519 and ECDHE \
                      that servers without X25519MLKEM768 use anyway"
        )]
        let ring = rustls::crypto::ring::default_provider();
        let tls = ureq::tls::TlsConfig::builder()
            .unversioned_rustls_crypto_provider(Arc::new(ring))
            .root_certs(roots)
            .build();
        let agent = ureq::Agent::config_builder()
            .tls_config(tls)
            .timeout_global(Some(endpoint.timeout))
            .http_status_as_error(false)
            .build()
            .into();
        HttpModel {
            endpoint,
            agent,
            structured_refused: AtomicBool::new(false),
        }
    }

    fn body(&self, request: &ChatRequest, structured: bool) -> Value {
        let mut body = json!({"model": self.endpoint.model, "messages": request.messages});
        if structured && let Some(schema) = &request.schema {
            body["response_format"] = json!({
                "type": "json_schema",
                "json_schema": {"name": "semantic_topology", "schema": schema, "strict": false},
            });
        }
        body
    }

    fn attempt(&self, body: &Value) -> Result<String, CallError> {
        let url = format!("{}/chat/completions", self.endpoint.base_url);
        let mut call = self
            .agent
            .post(&url)
            .header("Content-Type", "application/json");
        if let Some(key) = &self.endpoint.api_key {
            call = call.header("Authorization", &format!("Bearer {key}"));
        }
        let timeout = CallError::Timeout {
            seconds: self.endpoint.timeout.as_secs_f64(),
        };
        let transport = |e: ureq::Error| match e {
            ureq::Error::Timeout(_) => timeout.clone(),
            ureq::Error::Io(ref io) if io.kind() == std::io::ErrorKind::TimedOut => timeout.clone(),
            other => CallError::Transport {
                message: other.to_string(),
            },
        };
        let mut response = call.send(body.to_string().as_bytes()).map_err(transport)?;
        let status = response.status().as_u16();
        let text = response
            .body_mut()
            .with_config()
            .limit(BODY_LIMIT)
            .read_to_string()
            .map_err(transport)?;
        if status != 200 {
            return Err(CallError::Status {
                status,
                body: text.chars().take(500).collect(),
            });
        }
        message_text(&text)
    }
}

/// The assistant text of a chat-completion response body.
fn message_text(body: &str) -> Result<String, CallError> {
    let malformed = |m: &str| CallError::Malformed { message: m.into() };
    let value: Value =
        serde_json::from_str(body).map_err(|e| malformed(&format!("not JSON: {e}")))?;
    let message = value
        .pointer("/choices/0/message")
        .ok_or_else(|| malformed("no choices[0].message"))?;
    match message.get("content") {
        Some(Value::String(s)) => Ok(s.clone()),
        // Some servers return content as a list of typed parts.
        Some(Value::Array(parts)) => Ok(parts
            .iter()
            .filter_map(|p| p.get("text").and_then(Value::as_str))
            .collect::<Vec<_>>()
            .join("")),
        _ => match message.get("refusal").and_then(Value::as_str) {
            Some(r) => Err(malformed(&format!("the model refused: {r}"))),
            None => Err(malformed("choices[0].message.content is not text")),
        },
    }
}

/// Whether an error status says the structured-output parameter is unsupported.
fn refuses_structured(e: &CallError) -> bool {
    match e {
        CallError::Status { status, body } => {
            matches!(status, 400 | 404 | 415 | 422 | 501)
                && (body.contains("response_format") || body.contains("json_schema"))
        }
        _ => false,
    }
}

impl ChatModel for HttpModel {
    fn name(&self) -> &str {
        &self.endpoint.model
    }

    fn endpoint(&self) -> &str {
        &self.endpoint.base_url
    }

    fn complete(&self, request: &ChatRequest) -> Result<Reply, CallError> {
        let start = Instant::now();
        let mut structured = request.schema.is_some()
            && match self.endpoint.structured {
                Structured::Never => false,
                Structured::Always => true,
                Structured::Auto => !self.structured_refused.load(Ordering::Relaxed),
            };
        let mut attempts = 0;
        let mut wait = self.endpoint.backoff;
        loop {
            attempts += 1;
            match self.attempt(&self.body(request, structured)) {
                Ok(content) => {
                    return Ok(Reply {
                        content,
                        structured,
                        attempts,
                        latency: start.elapsed(),
                    });
                }
                Err(e)
                    if structured
                        && self.endpoint.structured == Structured::Auto
                        && refuses_structured(&e) =>
                {
                    self.structured_refused.store(true, Ordering::Relaxed);
                    structured = false;
                }
                Err(e) if e.transient() && attempts <= self.endpoint.retries => {
                    std::thread::sleep(wait);
                    wait *= 2;
                }
                Err(e) => return Err(e),
            }
        }
    }
}

#[cfg(test)]
mod https;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_string_and_part_contents() {
        let s = r#"{"choices":[{"message":{"role":"assistant","content":"{}"}}]}"#;
        assert_eq!(message_text(s).unwrap(), "{}");
        let p = r#"{"choices":[{"message":{"content":[{"type":"text","text":"{"},{"type":"text","text":"}"}]}}]}"#;
        assert_eq!(message_text(p).unwrap(), "{}");
        let r = r#"{"choices":[{"message":{"content":null,"refusal":"no"}}]}"#;
        assert!(message_text(r).unwrap_err().to_string().contains("refused"));
        assert!(matches!(
            message_text("[]"),
            Err(CallError::Malformed { .. })
        ));
        assert!(matches!(
            message_text("<html>"),
            Err(CallError::Malformed { .. })
        ));
    }

    #[test]
    fn classifies_transient_failures() {
        let status = |s| CallError::Status {
            status: s,
            body: String::new(),
        };
        assert!(status(429).transient() && status(503).transient());
        assert!(!status(401).transient() && !CallError::Timeout { seconds: 1.0 }.transient());
        assert!(refuses_structured(&CallError::Status {
            status: 400,
            body: "unknown field response_format".into()
        }));
    }

    #[test]
    fn endpoint_needs_a_model_and_a_url() {
        assert!(Endpoint::from_env(Some("ftp://x".into()), Some("m".into())).is_err());
        let e =
            Endpoint::from_env(Some("http://127.0.0.1:9/v1/".into()), Some("m".into())).unwrap();
        assert_eq!(e.base_url, "http://127.0.0.1:9/v1");
    }
}
