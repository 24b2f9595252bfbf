//! MCAP logs from Python: `read_mcap(path)` and the `mcap=` option of `simulate` and
//! `run_table`, over `twinworm_mcap` (the format is documented there).

use crate::convert::json_float;
use crate::error::Error;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use twinworm_control::telemetry::{Sample, Sink};
use twinworm_mcap::{
    CONFIG_TOPIC, MOVE_TOPIC, McapSink, MoveMessage, SAMPLE_TOPIC, SampleMessage, Saturation,
    TelemetryError, Worm,
    read::{self, ReadError},
};

/// A log file being written (into a partial file beside its path, renamed over it when
/// finished: `twinworm_mcap::output`).
pub type FileSink = McapSink<twinworm_mcap::Output>;

/// Records every sample into a `Vec` and, if given, into an MCAP log.
pub struct Tee<'a> {
    /// The samples, for the trace.
    pub samples: Vec<Sample<f64>>,
    /// The log, if any.
    pub log: Option<&'a mut FileSink>,
}

impl Sink<f64> for Tee<'_> {
    type Error = TelemetryError;
    fn record(&mut self, sample: &Sample<f64>) -> Result<(), TelemetryError> {
        self.samples.push(*sample);
        match &mut self.log {
            Some(log) => log.record(sample),
            None => Ok(()),
        }
    }
}

/// Everything a log holds, decoded.
#[derive(Debug, Default)]
pub struct Decoded {
    /// The samples, in file order.
    pub samples: Vec<SampleMessage>,
    /// The move summaries.
    pub moves: Vec<MoveMessage>,
    /// The configuration message (JSON), if any.
    pub config: Option<String>,
    /// Messages of other topics (identification...), as `(topic, log time ns, JSON)`.
    pub other: Vec<(String, u64, String)>,
    /// The scan: channels, span, truncation.
    pub scan: read::Scan,
}

/// Reads and decodes a log.
pub fn decode_log(bytes: &[u8]) -> Result<Decoded, ReadError> {
    let mut d = Decoded::default();
    // The configuration comes first; protobuf samples take their positions from its scale.
    let mut rad_per_count = f64::NAN;
    let scan = read::scan(bytes, |m| {
        match m.topic {
            SAMPLE_TOPIC => d.samples.push(read::decode_sample(&m, rad_per_count)?),
            MOVE_TOPIC => d.moves.push(read::decode(&m)?),
            CONFIG_TOPIC => {
                // Malformed JSON is handed to Python as it is, which reports it there.
                rad_per_count = read::decode::<serde_json::Value>(&m)
                    .map_or(f64::NAN, |config| read::rad_per_count(&config));
                d.config = Some(String::from_utf8_lossy(m.data).into_owned());
            }
            other => d.other.push((
                other.to_string(),
                m.log_time,
                String::from_utf8_lossy(m.data).into_owned(),
            )),
        }
        Ok(())
    })?;
    d.scan = scan;
    Ok(d)
}

/// One channel: topic, schema name, message encoding, messages, log time span (ns).
pub type ChannelRow = (String, String, String, u64, Option<(u64, u64)>);

/// One move summary as a dict, keyed and ordered as its message (`MoveMessage`'s serde form,
/// a float that is not finite as `None`, as serde JSON writes it).
fn move_py<'py>(py: Python<'py>, m: &MoveMessage) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("move", m.move_index)?;
    d.set_item("controller", &m.controller)?;
    d.set_item("class", &m.class)?;
    d.set_item("target_index", m.target_index)?;
    d.set_item("repeat", m.repeat)?;
    d.set_item("seed", m.seed)?;
    // Only when not the rigid wheel, as the message is written.
    if let Some(plant) = &m.plant {
        d.set_item("plant", plant)?;
    }
    d.set_item("start_time", json_float(m.start_time))?;
    d.set_item("target", m.target)?;
    d.set_item("final_counts", m.final_counts)?;
    d.set_item("final_error", m.final_error)?;
    d.set_item("settling_tick", m.settling_tick)?;
    d.set_item("settling_time", m.settling_time.and_then(json_float))?;
    d.set_item("overshoot", m.overshoot)?;
    d.set_item("limit_cycle", m.limit_cycle)?;
    d.set_item("final_kp", json_float(m.final_kp))?;
    d.set_item("fault", &m.fault)?;
    d.set_item("fault_tick", m.fault_tick)?;
    d.set_item("ticks", m.ticks)?;
    Ok(d)
}

/// Reads the MCAP log at `path` into plain columns (see `pytwinworm.read_mcap`).
#[pyfunction]
pub fn read_mcap_columns<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
) -> PyResult<Bound<'py, PyDict>> {
    let bytes = read::read_log_file(&path).map_err(|e| Error::Read(path.clone(), e))?;
    let d = py
        .detach(|| decode_log(&bytes))
        .map_err(|e| Error::Read(path.clone(), e))?;
    let s = &d.samples;
    let out = PyDict::new(py);
    let samples = PyDict::new(py);
    let f = |g: fn(&SampleMessage) -> f64| s.iter().map(g).collect::<Vec<f64>>();
    let i = |g: fn(&SampleMessage) -> i64| s.iter().map(g).collect::<Vec<i64>>();
    samples.set_item("move", i(|m| i64::from(m.move_index)).into_pyarray(py))?;
    samples.set_item("tick", i(|m| i64::from(m.tick)).into_pyarray(py))?;
    samples.set_item("time", f(|m| m.time).into_pyarray(py))?;
    samples.set_item("target", i(|m| m.target).into_pyarray(py))?;
    samples.set_item("counts", i(|m| m.counts).into_pyarray(py))?;
    samples.set_item("position", f(|m| m.position).into_pyarray(py))?;
    samples.set_item("error_counts", i(|m| m.error_counts).into_pyarray(py))?;
    samples.set_item("error", f(|m| m.error).into_pyarray(py))?;
    samples.set_item("velocity", f(|m| m.velocity).into_pyarray(py))?;
    samples.set_item("torque", f(|m| m.torque).into_pyarray(py))?;
    samples.set_item("p", f(|m| m.p).into_pyarray(py))?;
    samples.set_item("d", f(|m| m.d).into_pyarray(py))?;
    samples.set_item("i", f(|m| m.i).into_pyarray(py))?;
    samples.set_item("kp", f(|m| m.kp).into_pyarray(py))?;
    samples.set_item("kd", f(|m| m.kd).into_pyarray(py))?;
    samples.set_item("delta_kp", f(|m| m.delta_kp).into_pyarray(py))?;
    let saturation: Vec<i8> = s
        .iter()
        .map(|m| match m.saturation {
            Saturation::None => 0,
            Saturation::Upper => 1,
            Saturation::Lower => -1,
        })
        .collect();
    samples.set_item("saturation", saturation.into_pyarray(py))?;
    // The control worm, as `Plant.static_friction(worm=...)` spells it; "" before the first
    // nonzero torque.
    let worm: Vec<&str> = s
        .iter()
        .map(|m| match m.worm {
            Some(Worm::A) => "A",
            Some(Worm::B) => "B",
            None => "",
        })
        .collect();
    samples.set_item("worm", worm)?;
    let fault: Vec<Option<&str>> = s.iter().map(|m| m.fault.as_deref()).collect();
    samples.set_item("fault", fault)?;
    out.set_item("samples", samples)?;
    let moves = PyList::empty(py);
    for m in &d.moves {
        moves.append(move_py(py, m)?)?;
    }
    out.set_item("moves", moves)?;
    out.set_item("config_json", d.config)?;
    out.set_item("other", d.other)?;
    let channels: Vec<ChannelRow> = d
        .scan
        .channels
        .iter()
        .map(|c| {
            (
                c.topic.clone(),
                c.schema.clone(),
                c.message_encoding.clone(),
                c.messages,
                c.span_ns,
            )
        })
        .collect();
    out.set_item("channels", channels)?;
    out.set_item("truncated", d.scan.truncated)?;
    Ok(out)
}
