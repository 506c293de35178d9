//! The stream to a viewer, which may fail without failing the run: a viewer that is not there,
//! stops answering its connection or is closed mid-run loses the recording, never the run's
//! results (docs/decisions.md, "Rerun recordings").
//!
//! Rerun's gRPC sink connects in the background and blocks the logging thread once 100
//! messages wait for a connection that never comes; a run that ends then hangs for ever in
//! the stream's shutdown. [`ViewerSink`] keeps what is logged before the connection is up,
//! hands it over once it is, and drops it (and everything after) when the connection does not
//! come up within [`CONNECT_GRACE`] or is severed. What happened is kept in a [`ViewerLink`]
//! the [`super::RerunSink`] reads at its end, for one warning.

use ::rerun::log::LogMsg;
use ::rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How long a viewer may take to accept the connection, from when the stream was opened: a
/// local viewer answers in milliseconds; Rerun's own flush gives up after 5 s too.
pub const CONNECT_GRACE: Duration = Duration::from_secs(5);

/// What became of the viewer, shared by the sink and the recording that owns it.
#[derive(Debug, Clone)]
pub struct ViewerLink {
    url: String,
    lost: Arc<Mutex<Option<String>>>,
}

impl ViewerLink {
    /// Why the viewer at this link stopped getting the recording, once it did.
    pub fn lost(&self) -> Option<String> {
        let why = self.lost.lock().ok()?.clone()?;
        Some(format!(
            "the Rerun viewer at {} stopped taking the recording ({why}); the run went on \
             without it",
            self.url
        ))
    }

    fn lose(&self, why: impl FnOnce() -> String) {
        if let Ok(mut lost) = self.lost.lock() {
            lost.get_or_insert_with(why);
        }
    }
}

/// A gRPC sink that never blocks on a viewer that is not there (see the module docs).
pub struct ViewerSink {
    grpc: GrpcSink,
    /// Messages logged while connecting, in order.
    pending: Mutex<Vec<LogMsg>>,
    link: ViewerLink,
}

impl ViewerSink {
    pub fn new(grpc: GrpcSink, url: &str) -> (Self, ViewerLink) {
        let link = ViewerLink {
            url: url.to_owned(),
            lost: Arc::new(Mutex::new(None)),
        };
        let sink = Self {
            grpc,
            pending: Mutex::new(Vec::new()),
            link: link.clone(),
        };
        (sink, link)
    }

    /// Whether messages can go to the viewer now (`Some(true)`, after handing over what waited
    /// for the connection), are to wait for it (`Some(false)`: connecting) or are to be
    /// dropped (`None`: the viewer is lost, which the link now says).
    fn ready(&self, pending: &mut Vec<LogMsg>) -> Option<bool> {
        match self.grpc.status() {
            GrpcSinkConnectionState::Connected => {
                for msg in pending.drain(..) {
                    self.grpc.send(msg);
                }
                Some(true)
            }
            GrpcSinkConnectionState::Connecting { started } => {
                if started.elapsed() < CONNECT_GRACE {
                    Some(false)
                } else {
                    pending.clear();
                    self.link
                        .lose(|| format!("no connection after {} s", CONNECT_GRACE.as_secs()));
                    None
                }
            }
            GrpcSinkConnectionState::Disconnected(result) => {
                pending.clear();
                self.link.lose(|| match result {
                    Ok(()) => "it closed the connection".to_owned(),
                    Err(e) => e.to_string(),
                });
                None
            }
        }
    }
}

impl LogSink for ViewerSink {
    fn send(&self, msg: LogMsg) {
        let Ok(mut pending) = self.pending.lock() else {
            return;
        };
        match self.ready(&mut pending) {
            Some(true) => {
                drop(pending);
                // Blocks only while a connected viewer is behind (backpressure); a severed
                // connection returns at once.
                self.grpc.send(msg);
            }
            Some(false) => pending.push(msg),
            None => {}
        }
    }

    /// Waits (within the grace) for the connection, then for the viewer to take everything.
    /// A viewer that fails here is no flush error: its link reports it once, as a warning.
    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let start = std::time::Instant::now();
        loop {
            let ready = match self.pending.lock() {
                Ok(mut pending) => self.ready(&mut pending),
                Err(_) => None,
            };
            match ready {
                Some(true) => break,
                None => return Ok(()),
                Some(false) if start.elapsed() >= timeout => {
                    self.link
                        .lose(|| format!("no connection within the {timeout:?} flush"));
                    return Ok(());
                }
                Some(false) => std::thread::sleep(Duration::from_millis(10)),
            }
        }
        if let Err(e) = self.grpc.flush_blocking(timeout) {
            self.link.lose(|| e.to_string());
        }
        Ok(())
    }
}
