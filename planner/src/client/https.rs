//! HTTPS end to end on 127.0.0.1, with the cryptography the client is built with: a rustls
//! server presents a certificate for `localhost` from a test authority (`tests/tls/`, made
//! with openssl, valid to 2126) and answers a chat completion; a client trusting that
//! authority reads it, and the client as shipped (Mozilla's roots) refuses the certificate.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpListener;

use rustls::pki_types::pem::PemObject;
use rustls::pki_types::{CertificateDer, PrivateKeyDer};

use super::*;

const AUTHORITY: &[u8] = include_bytes!("../../tests/tls/ca.pem");
const CERTIFICATE: &[u8] = include_bytes!("../../tests/tls/localhost.pem");
const KEY: &[u8] = include_bytes!("../../tests/tls/localhost.key");

/// Answers one HTTPS connection on a free port with a chat completion of `content`; gives
/// the port.
fn serve(content: &'static str) -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    #[allow(deprecated, reason = "the client's provider, on the other end")]
    let ring = rustls::crypto::ring::default_provider();
    let config = rustls::ServerConfig::builder_with_provider(Arc::new(ring))
        .with_safe_default_protocol_versions()
        .unwrap()
        .with_no_client_auth()
        .with_single_cert(
            vec![CertificateDer::from_pem_slice(CERTIFICATE).unwrap()],
            PrivateKeyDer::from_pem_slice(KEY).unwrap(),
        )
        .unwrap();
    std::thread::spawn(move || {
        let (tcp, _) = listener.accept().unwrap();
        tcp.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        let connection = rustls::ServerConnection::new(Arc::new(config)).unwrap();
        let mut tls = rustls::StreamOwned::new(connection, tcp);
        // A client that refuses the certificate ends the handshake: nothing to answer.
        let _ = answer(&mut tls, content);
    });
    port
}

/// Reads one request (its headers, then the body its Content-Length gives) and answers it.
fn answer<S: Read + Write>(
    tls: &mut rustls::StreamOwned<rustls::ServerConnection, S>,
    content: &str,
) -> std::io::Result<()> {
    let mut reader = BufReader::new(&mut *tls);
    let mut length = 0;
    loop {
        let mut line = String::new();
        reader.read_line(&mut line)?;
        if line.trim().is_empty() {
            break;
        }
        if let Some((name, value)) = line.split_once(':')
            && name.eq_ignore_ascii_case("content-length")
        {
            length = value.trim().parse().unwrap_or(0);
        }
    }
    reader.read_exact(&mut vec![0; length])?;
    let body = json!({"choices": [{"message": {"role": "assistant", "content": content}}]});
    let body = body.to_string();
    write!(
        tls,
        "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )?;
    tls.conn.send_close_notify();
    tls.flush()
}

fn endpoint(port: u16) -> Endpoint {
    Endpoint {
        base_url: format!("https://localhost:{port}/v1"),
        model: "local".into(),
        api_key: None,
        timeout: Duration::from_secs(10),
        retries: 0,
        backoff: Duration::ZERO,
        structured: Structured::Never,
    }
}

fn request() -> ChatRequest {
    ChatRequest {
        messages: Vec::new(),
        schema: None,
    }
}

#[test]
fn a_chat_completion_comes_back_over_https() {
    let port = serve("{\"entities\": []}");
    let authority = ureq::tls::Certificate::from_pem(AUTHORITY).unwrap();
    let roots = ureq::tls::RootCerts::new_with_certs(&[authority]);
    let reply = HttpModel::trusting(endpoint(port), roots)
        .complete(&request())
        .unwrap();
    assert_eq!(reply.content, "{\"entities\": []}");
}

#[test]
fn the_shipped_client_refuses_a_certificate_no_public_authority_signed() {
    let port = serve("{}");
    let refused = HttpModel::new(endpoint(port)).complete(&request());
    match refused {
        Err(CallError::Transport { message }) => {
            assert!(message.contains("UnknownIssuer"), "{message}")
        }
        other => panic!("expected a refused certificate, got {other:?}"),
    }
}
