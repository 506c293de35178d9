//! A recording stream from the command line's wishes: save to a file, spawn a viewer, connect
//! to a running one (named as Rerun's own tools name them), or any file-and-viewer mix.

use super::viewer::{ViewerLink, ViewerSink};
use super::{RerunError, RerunSink};
use ::rerun::external::re_uri::ProxyUri;
use ::rerun::sink::{FileSink, GrpcSink, LogSink};
use std::net::{TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::Duration;

/// Where a running viewer listens by default (`rerun` with no arguments).
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// How to get the viewer of the SDK's version.
pub const VIEWER_INSTALL_HINT: &str = "pip install rerun-sdk==0.36.3";

/// Application id of every axode recording (the viewer groups recordings by it).
const APP_ID: &str = "axode";

/// What to do with a recording; nothing is recorded when all are off.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RerunTarget {
    /// Write an .rrd file here.
    pub save: Option<PathBuf>,
    /// Start a viewer (`rerun` on PATH) and stream to it.
    pub spawn: bool,
    /// Stream to a running viewer at this URL.
    pub connect: Option<String>,
}

impl RerunTarget {
    pub fn is_empty(&self) -> bool {
        self.save.is_none() && !self.spawn && self.connect.is_none()
    }
}

/// An opened recording (`None` when nothing could or should be recorded) and what the user
/// should be told about it.
pub struct Opened {
    pub sink: Option<RerunSink>,
    pub warnings: Vec<String>,
}

/// Builds the stream `target` asks for, named `recording_name` in the viewer.
///
/// A `--spawn` that finds no viewer is not an error: it yields a warning with the install hint
/// and the run goes on (recording only to the file, if one was asked for); so does a
/// `--connect` with no viewer listening at its URL. A viewer that goes away later is reported
/// by [`RerunSink::viewer_warning`] at the end. A file that cannot be created, a URL that is
/// not a Rerun proxy URL, or a viewer that fails to start are errors.
pub fn open(recording_name: &str, target: &RerunTarget) -> Result<Opened, RerunError> {
    let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
    let mut warnings = Vec::new();
    if let Some(path) = &target.save {
        let sink = FileSink::new(path).map_err(|e| RerunError::Save {
            path: path.clone(),
            message: e.to_string(),
        })?;
        sinks.push(Box::new(sink));
    }
    let mut viewer: Option<ViewerLink> = None;
    let url = if target.spawn {
        // Waiting for the viewer to listen (a few seconds at most) lets the check below, and
        // the viewer's connection grace (`viewer.rs`), start from a viewer that is there.
        let options = ::rerun::SpawnOptions {
            wait_for_bind: true,
            ..::rerun::SpawnOptions::default()
        };
        match ::rerun::spawn(&options) {
            Ok(info) => Some(format!("rerun+http://127.0.0.1:{}/proxy", info.port)),
            Err(::rerun::SpawnError::ExecutableNotFoundInPath { .. }) => {
                warnings.push(format!(
                    "--spawn: no Rerun viewer (`rerun`) on PATH; install the one matching this \
                     build with `{VIEWER_INSTALL_HINT}`; going on without a viewer"
                ));
                None
            }
            Err(e) => {
                return Err(RerunError::Spawn {
                    message: e.to_string(),
                })
            }
        }
    } else {
        target.connect.clone()
    };
    if let Some(url) = url {
        let uri = url
            .parse::<::rerun::external::re_uri::ProxyUri>()
            .map_err(|e| RerunError::Connect {
                url: url.clone(),
                message: format!("{e} (expected e.g. {DEFAULT_CONNECT_URL})"),
            })?;
        match listening(&uri) {
            Ok(()) => {
                let (sink, link) = ViewerSink::new(GrpcSink::new(uri), &url);
                sinks.push(Box::new(sink));
                viewer = Some(link);
            }
            Err(why) => warnings.push(format!(
                "no Rerun viewer at {url} ({why}); the run goes on without it"
            )),
        }
    }
    let to_viewer = sinks.len() > usize::from(target.save.is_some());
    if sinks.is_empty() {
        return Ok(Opened {
            sink: None,
            warnings,
        });
    }
    // What is logged row by row is gathered into one chunk per entity per tick; a file gains
    // nothing from 5 ticks a second but a chunk's overhead, so a file-only recording ticks every
    // 2 s (docs/decisions.md, "Batching"); a viewer gets the default 0.2 s.
    let batcher = ::rerun::log::ChunkBatcherConfig {
        flush_tick: if to_viewer {
            ::rerun::log::ChunkBatcherConfig::DEFAULT.flush_tick
        } else {
            std::time::Duration::from_secs(2)
        },
        ..::rerun::log::ChunkBatcherConfig::DEFAULT
    };
    let rec = ::rerun::RecordingStreamBuilder::new(APP_ID)
        .recording_name(recording_name)
        .batcher_config(batcher)
        .set_sinks(sinks)
        .map_err(RerunError::log)?;
    let mut sink = RerunSink::new(rec);
    sink.viewer = viewer;
    Ok(Opened {
        sink: Some(sink),
        warnings,
    })
}

/// How long the check that a viewer listens waits for its answer: a viewer on this machine
/// or the local network answers in milliseconds.
const PROBE_TIMEOUT: Duration = Duration::from_secs(1);

/// Whether something accepts a TCP connection at the URL's host and port, or why not. Rerun's
/// gRPC sink would retry in the background for ever and block the run once its queue is full
/// (`viewer.rs`); a viewer that is not there is better told at once.
fn listening(uri: &ProxyUri) -> Result<(), String> {
    let origin = &uri.origin;
    let addrs = format!("{}:{}", origin.host, origin.port)
        .to_socket_addrs()
        .map_err(|e| e.to_string())?;
    let mut why = format!("{} resolves to no address", origin.host);
    for addr in addrs {
        match TcpStream::connect_timeout(&addr, PROBE_TIMEOUT) {
            Ok(_) => return Ok(()),
            Err(e) => why = e.to_string(),
        }
    }
    Err(why)
}
