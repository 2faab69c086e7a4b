//! The JSONL call log: every model call (request, response, latency, outcome) appended as one
//! line, so that a session can be scored, resumed or replayed offline.

use std::collections::HashMap;
use std::io::{BufRead, Write};
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, SystemTime};

use serde::{Deserialize, Serialize};

use crate::client::{CallError, ChatModel, ChatRequest, Message, Reply};

/// One logged call.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CallRecord {
    /// What the call was for (`e1/lp-01/R`, `plan/round-0`).
    pub key: String,
    /// Hash of the request's messages and schema: the replay key.
    pub request_hash: String,
    /// Seconds since the Unix epoch when the call started.
    pub time: f64,
    /// Model name.
    pub model: String,
    /// Endpoint base URL.
    pub endpoint: String,
    /// Prompt template version.
    pub template: String,
    /// The messages sent.
    pub messages: Vec<Message>,
    /// Whether a JSON Schema went with the request.
    pub schema: bool,
    /// The reply's text, when there was one.
    pub response: Option<String>,
    /// Seconds from request to reply or failure.
    pub latency: f64,
    /// HTTP attempts.
    pub attempts: u32,
    /// Whether the endpoint enforced the schema.
    pub structured: bool,
    /// Why there is no reply.
    pub error: Option<CallError>,
}

impl CallRecord {
    /// `ok` or the failure's label.
    pub fn outcome(&self) -> &'static str {
        self.error.as_ref().map_or("ok", CallError::label)
    }
}

/// FNV-1a of the canonical request JSON: stable across runs and platforms.
pub fn request_hash(request: &ChatRequest) -> String {
    let text =
        serde_json::json!({"messages": request.messages, "schema": request.schema}).to_string();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// An append-only JSONL log shared by concurrent callers.
pub struct CallLog {
    file: Mutex<std::fs::File>,
}

impl CallLog {
    /// Opens (creating) a log for appending.
    pub fn append_to(path: &Path) -> std::io::Result<CallLog> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)?;
        Ok(CallLog {
            file: Mutex::new(file),
        })
    }

    /// Appends one record as one line, flushed, so a crash loses at most the call in flight.
    pub fn write(&self, record: &CallRecord) -> std::io::Result<()> {
        let mut line = serde_json::to_string(record).map_err(std::io::Error::other)?;
        line.push('\n');
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(line.as_bytes())?;
        file.flush()
    }
}

/// A line of a log that is not a record.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file cannot be read.
    #[error("cannot read {0}: {1}")]
    Io(String, std::io::Error),
    /// A line is not a call record.
    #[error("{path}:{line}: not a call record: {message}")]
    Line {
        /// File.
        path: String,
        /// 1-based line.
        line: usize,
        /// Parse error.
        message: String,
    },
}

/// Reads every record of a log in order. A truncated last line (a crash mid-write) is
/// skipped; any other bad line is an error.
pub fn read(path: &Path) -> Result<Vec<CallRecord>, ReadError> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| ReadError::Io(shown.clone(), e))?;
    let lines: Vec<String> = std::io::BufReader::new(file)
        .lines()
        .collect::<Result<_, _>>()
        .map_err(|e| ReadError::Io(shown.clone(), e))?;
    let mut records = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str(line) {
            Ok(r) => records.push(r),
            Err(_) if i + 1 == lines.len() && !line.ends_with('}') => {}
            Err(e) => {
                return Err(ReadError::Line {
                    path: shown,
                    line: i + 1,
                    message: e.to_string(),
                });
            }
        }
    }
    Ok(records)
}

/// Whether `path` looks like a call log: its first line is an object with a request hash.
/// Unreadable files are not (reading them says why).
pub fn is_call_log(path: &Path) -> bool {
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let first = std::io::BufReader::new(file)
        .lines()
        .map_while(Result::ok)
        .find(|l| !l.trim().is_empty());
    first
        .and_then(|l| serde_json::from_str::<serde_json::Value>(&l).ok())
        .is_some_and(|v| v.get("request_hash").is_some())
}

/// Makes one call and logs it.
pub fn call(
    model: &dyn ChatModel,
    request: &ChatRequest,
    key: &str,
    log: Option<&CallLog>,
) -> (Result<Reply, CallError>, CallRecord) {
    let time = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap_or_default()
        .as_secs_f64();
    let started = std::time::Instant::now();
    let result = model.complete(request);
    let latency = match &result {
        Ok(r) => r.latency,
        Err(_) => started.elapsed(),
    };
    let record = CallRecord {
        key: key.into(),
        request_hash: request_hash(request),
        time,
        model: model.name().into(),
        endpoint: model.endpoint().into(),
        template: crate::prompt::TEMPLATE_VERSION.into(),
        messages: request.messages.clone(),
        schema: request.schema.is_some(),
        response: result.as_ref().ok().map(|r| r.content.clone()),
        latency: latency.as_secs_f64(),
        attempts: result.as_ref().map_or(0, |r| r.attempts),
        structured: result.as_ref().is_ok_and(|r| r.structured),
        error: result.as_ref().err().cloned(),
    };
    if let Some(log) = log
        && let Err(e) = log.write(&record)
    {
        eprintln!("warning: cannot append to the call log: {e}");
    }
    (result, record)
}

/// A model that answers from a log: the last record of each request hash.
pub struct Replay {
    name: String,
    by_request: HashMap<String, CallRecord>,
}

impl Replay {
    /// Replays a log's records.
    pub fn new(records: Vec<CallRecord>) -> Replay {
        let name = records
            .first()
            .map_or_else(|| "replay".into(), |r| r.model.clone());
        let by_request = records
            .into_iter()
            .map(|r| (r.request_hash.clone(), r))
            .collect();
        Replay { name, by_request }
    }
}

impl ChatModel for Replay {
    fn name(&self) -> &str {
        &self.name
    }

    fn endpoint(&self) -> &str {
        "replay"
    }

    fn complete(&self, request: &ChatRequest) -> Result<Reply, CallError> {
        let record = self
            .by_request
            .get(&request_hash(request))
            .ok_or(CallError::NotRecorded)?;
        match (&record.response, &record.error) {
            (Some(content), _) => Ok(Reply {
                content: content.clone(),
                structured: record.structured,
                attempts: record.attempts,
                latency: Duration::from_secs_f64(record.latency.max(0.0)),
            }),
            (None, Some(e)) => Err(e.clone()),
            (None, None) => Err(CallError::NotRecorded),
        }
    }
}
