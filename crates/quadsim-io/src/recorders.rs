//! Run recorders: an MCAP log that Foxglove opens, and a CSV of the main time series.
//!
//! **MCAP** (JSON message encoding, JSON-Schema schemas, log time = simulated time in ns, chunks
//! compressed with zstd):
//! - `/tf` — `foxglove.FrameTransforms`: one message per sample holding `world → <frame>` for
//!   the structure and every rotor and blade segment;
//! - `/scene` — `foxglove.SceneUpdate`, once: arms, hubs and blades as frame-locked cubes and
//!   cylinders, so the 3D panel draws the vehicle moving;
//! - `/reference` — `foxglove.PoseInFrame`: the reference position and yaw in `world`;
//! - `/state`, `/control`, `/aero` — `quadsim.State`, `quadsim.Control`, `quadsim.Aero`:
//!   the structure's state (position, velocity, acceleration, attitude, rates, rotor speeds, flap
//!   angles), the control torques by component, and the aerodynamic loads per blade;
//! - the scenario itself as the attachment `scenario.toml`, and the run's parameters and metrics
//!   as the metadata records `parameters` and `metrics`.
//!
//! Write errors inside [`Recorder::record`] cannot be returned through the trait; the first is
//! kept and returned by `finish`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::mpsc::{Receiver, Sender};

use nalgebra::{Quaternion, UnitQuaternion};
use quadsim_core::multibody::model::{Model, Shape};
use quadsim_core::rotorcraft::VehicleLayout;
use quadsim_core::scenario::{Metrics, Recorder, Sample};
use serde_json::{json, Value};

use crate::mcap_messages as msg;
use crate::writer_thread::WriterThread;
use crate::IoError;

/// An MCAP writer's error, naming the log.
fn log_error(path: &Path, e: mcap::McapError) -> IoError {
    IoError::Log {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// An OS error writing `path`.
fn file_error(path: &Path, error: std::io::Error) -> IoError {
    IoError::File {
        path: path.display().to_string(),
        error,
    }
}

const VEC3: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}"#;
const QUAT: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}"#;
const TIME: &str =
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}}"#;

fn pose_schema() -> String {
    format!(r#"{{"type":"object","properties":{{"position":{VEC3},"orientation":{QUAT}}}}}"#)
}

fn frame_transforms_schema() -> String {
    format!(
        r#"{{"title":"foxglove.FrameTransforms","type":"object","properties":{{"transforms":{{"type":"array","items":{{"title":"foxglove.FrameTransform","type":"object","properties":{{"timestamp":{TIME},"parent_frame_id":{{"type":"string"}},"child_frame_id":{{"type":"string"}},"translation":{VEC3},"rotation":{QUAT}}}}}}}}}}}"#
    )
}

fn pose_in_frame_schema() -> String {
    format!(
        r#"{{"title":"foxglove.PoseInFrame","type":"object","properties":{{"timestamp":{TIME},"frame_id":{{"type":"string"}},"pose":{}}}}}"#,
        pose_schema()
    )
}

fn scene_update_schema() -> String {
    let color = r#"{"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}}"#;
    let cube = format!(
        r#"{{"type":"object","properties":{{"pose":{},"size":{VEC3},"color":{color}}}}}"#,
        pose_schema()
    );
    let cylinder = format!(
        r#"{{"type":"object","properties":{{"pose":{},"size":{VEC3},"bottom_scale":{{"type":"number"}},"top_scale":{{"type":"number"}},"color":{color}}}}}"#,
        pose_schema()
    );
    let list = |items: &str| format!(r#"{{"type":"array","items":{items}}}"#);
    let any = r#"{"type":"array","items":{"type":"object"}}"#;
    let entity = format!(
        r#"{{"type":"object","properties":{{"timestamp":{TIME},"frame_id":{{"type":"string"}},"id":{{"type":"string"}},"lifetime":{TIME},"frame_locked":{{"type":"boolean"}},"metadata":{any},"arrows":{any},"cubes":{},"spheres":{any},"cylinders":{},"lines":{any},"triangles":{any},"texts":{any},"models":{any}}}}}"#,
        list(&cube),
        list(&cylinder)
    );
    format!(
        r#"{{"title":"foxglove.SceneUpdate","type":"object","properties":{{"deletions":{any},"entities":{}}}}}"#,
        list(&entity)
    )
}

fn free_schema(title: &str, description: &str) -> String {
    json!({"title": title, "description": description, "type": "object"}).to_string()
}

fn time(t: f64) -> msg::Time {
    msg::Time::at(t)
}

fn quat_json(rot: &nalgebra::Matrix3<f64>) -> msg::Quaternion {
    msg::Quaternion::of_matrix(rot)
}

fn v3(v: &nalgebra::Vector3<f64>) -> msg::Vector3 {
    msg::Vector3::from(v)
}

/// Channel ids of the MCAP log.
#[derive(Clone, Copy)]
struct Channels {
    tf: u16,
    scene: u16,
    reference: u16,
    state: u16,
    control: u16,
    aero: u16,
}

/// Writes one run's MCAP log.
///
/// The simulation thread only copies each sample's numbers into a `Tick`; the log's
/// [`WriterThread`], which owns the MCAP writer, rounds and serialises them (JSON), compresses
/// the chunks and writes the file. Ticks travel in batches of `TICKS_PER_BATCH` and come back
/// for reuse.
pub struct McapRecorder {
    scene_written: bool,
    /// The batch being filled.
    batch: TickBatch,
    writer: WriterThread<Job, TickBatch>,
}

/// What the five per-tick messages (`/tf`, `/reference`, `/state`, `/control`, `/aero`) need
/// from one sample, owned. Its vectors keep their capacity from tick to tick.
#[derive(Default)]
struct Tick {
    t: f64,
    /// Each frame's pose in the world, in [`Model::frames`]' order.
    frames: Vec<quadsim_core::math::spatial::Pose>,
    reference: quadsim_core::control::reference::RefSample,
    measurement: quadsim_core::control::Measurement,
    body_rates: nalgebra::Vector3<f64>,
    flaps: Vec<f64>,
    torques: quadsim_core::control::TorqueBreakdown,
    motor_current: Vec<f64>,
    aero: AeroTick,
}

/// The logged part of [`quadsim_core::rotorcraft::aero::AeroOutput`].
#[derive(Default)]
struct AeroTick {
    blade_lift: Vec<f64>,
    blade_drag: Vec<f64>,
    blade_pressure_centre: Vec<f64>,
    blade_alpha: Vec<f64>,
    rotor_thrust: Vec<f64>,
    rotor_drag_moment: Vec<f64>,
    rotor_inflow: Vec<f64>,
    inflow_state: Vec<f64>,
    stalled_points: usize,
}

/// `to = from`, reusing `to`'s storage.
fn set(to: &mut Vec<f64>, from: &[f64]) {
    to.clear();
    to.extend_from_slice(from);
}

impl Tick {
    /// Copies what the messages need out of `s`.
    fn fill(&mut self, s: &Sample) {
        self.t = s.t;
        self.frames.clear();
        self.frames
            .extend(s.model.frames.iter().map(|f| match f.body {
                Some(b) => s.data.world_from_body[b].compose(&f.body_from_frame),
                None => f.body_from_frame,
            }));
        self.reference = *s.reference;
        self.measurement.copy_from(s.measurement);
        self.body_rates = s.data.vel[s.layout.structure.body].ang;
        self.flaps.clear();
        self.flaps.extend(s.layout.hinges().map(|h| s.q[h.idx_q]));
        self.torques.copy_from(s.torques);
        set(&mut self.motor_current, s.motor_current);
        let (a, to) = (s.aero, &mut self.aero);
        set(&mut to.blade_lift, &a.blade_lift);
        set(&mut to.blade_drag, &a.blade_drag);
        to.blade_pressure_centre.clear();
        to.blade_pressure_centre.extend(a.blade_pressure_centres());
        to.blade_alpha.clear();
        to.blade_alpha.extend(a.blade_alphas());
        set(&mut to.rotor_thrust, &a.rotor_thrust);
        set(&mut to.rotor_drag_moment, &a.rotor_drag_moment);
        set(&mut to.rotor_inflow, &a.rotor_inflow);
        set(&mut to.inflow_state, s.inflow_state);
        to.stalled_points = a.stalled_points;
    }
}

/// Ticks for the writer thread: the first `len` of `ticks` are filled.
#[derive(Default)]
struct TickBatch {
    ticks: Vec<Tick>,
    len: usize,
}

impl TickBatch {
    /// The next tick to fill, reusing one left from an earlier batch.
    fn next(&mut self) -> &mut Tick {
        if self.len == self.ticks.len() {
            self.ticks.push(Tick::default());
        }
        self.len += 1;
        &mut self.ticks[self.len - 1]
    }
}

/// What the writer thread is asked to write.
enum Job {
    /// The `/scene` message, serialised, at its time, and the frames' names for `/tf`.
    Scene {
        payload: Vec<u8>,
        t: f64,
        frame_names: Vec<String>,
    },
    Ticks(TickBatch),
    Metadata(mcap::records::Metadata),
}

/// Ticks per batch: ten at the default 100 Hz, a tenth of a second of simulated time.
const TICKS_PER_BATCH: usize = 10;

/// The writer thread's MCAP writer with its message counter and serialisation buffer.
struct LogWriter {
    path: std::path::PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    sequence: u32,
    buf: Vec<u8>,
}

impl LogWriter {
    /// Writes `value` as JSON on `channel` at simulated time `t`.
    fn put(&mut self, channel: u16, t: f64, value: &impl serde::Serialize) -> Result<(), IoError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, value).expect("JSON values serialise");
        let payload = std::mem::take(&mut self.buf);
        let result = self.put_bytes(channel, t, &payload);
        self.buf = payload;
        result
    }

    /// Writes the serialised message `payload` on `channel` at simulated time `t`.
    fn put_bytes(&mut self, channel: u16, t: f64, payload: &[u8]) -> Result<(), IoError> {
        let ns = (t * 1e9).round() as u64;
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer
            .write_to_known_channel(&header, payload)
            .map_err(|e| log_error(&self.path, e))
    }

    /// The five messages of one tick.
    fn tick(&mut self, c: Channels, frame_names: &[String], k: &Tick) -> Result<(), IoError> {
        let stamp = time(k.t);
        let transforms: Vec<msg::FrameTransform> = k
            .frames
            .iter()
            .zip(frame_names)
            .map(|(pose, name)| msg::FrameTransform {
                timestamp: stamp,
                parent_frame_id: "world",
                child_frame_id: name,
                translation: v3(&pose.pos),
                rotation: quat_json(&pose.rot),
            })
            .collect();
        self.put(
            c.tf,
            k.t,
            &msg::FrameTransforms {
                transforms: &transforms,
            },
        )?;
        let r = &k.reference;
        let yaw_q = UnitQuaternion::from_quaternion(Quaternion::new(
            (0.5 * r.yaw[0]).cos(),
            0.0,
            0.0,
            (0.5 * r.yaw[0]).sin(),
        ));
        self.put(
            c.reference,
            k.t,
            &msg::PoseInFrame {
                timestamp: stamp,
                frame_id: "world",
                pose: msg::Pose {
                    position: v3(&r.pos[0]),
                    orientation: msg::Quaternion::of(&yaw_q),
                },
            },
        )?;
        let m = &k.measurement;
        self.put(
            c.state,
            k.t,
            &msg::State {
                t: k.t,
                position: v3(&m.pos),
                velocity: v3(&m.vel),
                acceleration: v3(&m.acc),
                euler: v3(&m.euler[0]),
                euler_rates: v3(&m.euler[1]),
                euler_accelerations: v3(&m.euler[2]),
                body_rates: v3(&k.body_rates),
                rotor_speeds: msg::Rounded(&m.rotor_speed),
                flap_angles: msg::Rounded(&k.flaps),
                reference: v3(&r.pos[0]),
                reference_yaw: msg::rounded(r.yaw[0]),
            },
        )?;
        let tq = &k.torques;
        self.put(
            c.control,
            k.t,
            &msg::Control {
                t: k.t,
                height: msg::Rounded(&tq.height),
                roll: msg::Rounded(&tq.roll),
                pitch: msg::Rounded(&tq.pitch),
                yaw: msg::Rounded(&tq.yaw),
                counter_drag: msg::Rounded(&tq.counter_drag),
                total: msg::Rounded(&tq.total),
                attitude_ref: msg::Rounded(&tq.attitude_ref),
                feedback_acceleration: msg::Rounded(&tq.feedback_acceleration),
                adaptive_weight: msg::rounded(tq.adaptive_weight),
                motor_current: msg::Rounded(&k.motor_current),
            },
        )?;
        let a = &k.aero;
        self.put(
            c.aero,
            k.t,
            &msg::Aero {
                t: k.t,
                blade_lift: msg::Rounded(&a.blade_lift),
                blade_drag: msg::Rounded(&a.blade_drag),
                blade_pressure_centre: msg::Rounded(&a.blade_pressure_centre),
                blade_alpha: msg::Rounded(&a.blade_alpha),
                rotor_thrust: msg::Rounded(&a.rotor_thrust),
                rotor_drag_moment: msg::Rounded(&a.rotor_drag_moment),
                rotor_inflow: msg::Rounded(&a.rotor_inflow),
                inflow_state: msg::Rounded(&a.inflow_state),
                stalled_points: a.stalled_points,
            },
        )
    }
}

/// The writer thread: writes every job in order, then closes the file when the recorder hangs
/// up. Stops at the first error, which `finish` reports.
fn write_log(
    mut w: LogWriter,
    channels: Channels,
    jobs: Receiver<Job>,
    free: Sender<TickBatch>,
) -> Result<(), IoError> {
    let mut frame_names = Vec::new();
    for job in jobs {
        match job {
            Job::Scene {
                payload,
                t,
                frame_names: names,
            } => {
                w.put_bytes(channels.scene, t, &payload)?;
                frame_names = names;
            }
            Job::Ticks(mut batch) => {
                for k in &batch.ticks[..batch.len] {
                    w.tick(channels, &frame_names, k)?;
                }
                batch.len = 0;
                // The recorder may have finished already; the batch is then simply dropped.
                let _ = free.send(batch);
            }
            Job::Metadata(m) => w
                .writer
                .write_metadata(&m)
                .map_err(|e| log_error(&w.path, e))?,
        }
    }
    w.writer.finish().map_err(|e| log_error(&w.path, e))?;
    Ok(())
}

impl McapRecorder {
    /// Creates `path`, with the scenario text `scenario_toml` as an attachment.
    pub fn create(path: &Path, scenario_toml: &str) -> Result<Self, IoError> {
        let file = File::create(path).map_err(|error| IoError::File {
            path: path.display().to_string(),
            error,
        })?;
        // zstd chunks at level 1 (zstd's fast strategy): on the default run (8 s at 100 Hz,
        // values to nine digits) it gives 1.54 MB against 1.65 MB at the default level 3, in
        // less time; level 9 was larger than level 1 on the 17-digit logs too.
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            // One thread: a sweep already runs one run per core.
            .compression_threads(0)
            .create(BufWriter::new(file))
            .map_err(|e| log_error(path, e))?;
        let meta = BTreeMap::new();
        let channel = |w: &mut mcap::Writer<BufWriter<File>>,
                       topic: &str,
                       name: &str,
                       schema: String|
         -> Result<u16, IoError> {
            let id = w
                .add_schema(name, "jsonschema", schema.as_bytes())
                .map_err(|e| log_error(path, e))?;
            w.add_channel(id, topic, "json", &meta)
                .map_err(|e| log_error(path, e))
        };
        let channels = Channels {
            tf: channel(&mut w, "/tf", "foxglove.FrameTransforms", frame_transforms_schema())?,
            scene: channel(&mut w, "/scene", "foxglove.SceneUpdate", scene_update_schema())?,
            reference: channel(&mut w, "/reference", "foxglove.PoseInFrame", pose_in_frame_schema())?,
            state: channel(&mut w, "/state", "quadsim.State", free_schema("quadsim.State", "Structure state: world position/velocity/acceleration (m, m/s, m/s^2), Z-Y-X Euler angles/rates/accelerations (rad), body rates (rad/s), rotor speeds signed about +Z (rad/s), flap angles (rad, tip up positive)"))?,
            control: channel(&mut w, "/control", "quadsim.Control", free_schema("quadsim.Control", "Motor torques per rotor by PVA component (N m, signed about +Z): height (16), roll (17)-(18), pitch (19)-(20), yaw (21)-(22), counter_drag (33), total after saturation (29)-(32); with DC motors motor_current (A)"))?,
            aero: channel(&mut w, "/aero", "quadsim.Aero", free_schema("quadsim.Aero", "Aerodynamic loads per blade (index rotor*B+blade): lift and drag (N), pressure centre (m), mean angle of attack (rad); per rotor thrust (N), drag moment (N m) and induced velocity rotor_inflow (m/s); with Pitt-Peters inflow_state: nu0, nu_x, nu_y per rotor (m/s, structure axes)"))?,
        };
        w.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: "scenario.toml".into(),
            media_type: "application/toml".into(),
            data: std::borrow::Cow::Borrowed(scenario_toml.as_bytes()),
        })
        .map_err(|e| log_error(path, e))?;
        let log = LogWriter {
            path: path.to_path_buf(),
            writer: w,
            sequence: 0,
            buf: Vec::with_capacity(4096),
        };
        let writer = WriterThread::spawn("mcap-writer", path, move |jobs, free| {
            write_log(log, channels, jobs, free)
        })?;
        Ok(Self {
            scene_written: false,
            batch: TickBatch::default(),
            writer,
        })
    }

    /// Hands the filled ticks to the writer thread and starts an emptied batch.
    fn send_batch(&mut self) {
        if self.batch.len == 0 {
            return;
        }
        let next = self.writer.recycled();
        let full = std::mem::replace(&mut self.batch, next);
        self.writer.send(Job::Ticks(full));
    }

    /// The `/scene` message (arms, hubs and blades as frame-locked shapes), once.
    fn scene(model: &Model, layout: &VehicleLayout, t: f64) -> Job {
        let mut entities = Vec::new();
        for (i, f) in model.frames.iter().enumerate() {
            let Some(shape) = model.description.bodies[i].shape else {
                continue;
            };
            let (mut cubes, mut cylinders) = (Vec::new(), Vec::new());
            let identity = json!({"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0});
            match shape {
                Shape::Box { size, center } => {
                    let pos = json!({"x": center[0], "y": center[1], "z": center[2]});
                    let is_structure = i == layout.structure.frame;
                    let color = if is_structure {
                        json!({"r": 0.2, "g": 0.2, "b": 0.25, "a": 1.0})
                    } else {
                        json!({"r": 0.9, "g": 0.5, "b": 0.1, "a": 1.0})
                    };
                    cubes.push(json!({"pose": {"position": pos, "orientation": identity}, "size": {"x": size[0], "y": size[1], "z": size[2]}, "color": color}));
                    if is_structure {
                        // The structure is drawn as a "+": a second arm along Y.
                        cubes.push(json!({"pose": {"position": pos, "orientation": identity}, "size": {"x": size[1], "y": size[0], "z": size[2]}, "color": color}));
                    }
                }
                Shape::Cylinder {
                    radius,
                    length,
                    center,
                } => {
                    cylinders.push(json!({"pose": {"position": {"x": center[0], "y": center[1], "z": center[2]}, "orientation": identity}, "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": length}, "bottom_scale": 1.0, "top_scale": 1.0, "color": {"r": 0.3, "g": 0.5, "b": 0.8, "a": 1.0}}));
                }
            }
            entities.push(json!({
                "timestamp": time(t), "frame_id": f.name, "id": f.name, "lifetime": {"sec": 0, "nsec": 0},
                "frame_locked": true, "metadata": [], "arrows": [], "cubes": cubes, "spheres": [], "cylinders": cylinders,
                "lines": [], "triangles": [], "texts": [], "models": [],
            }));
        }
        Job::Scene {
            payload: json!({"deletions": [], "entities": entities})
                .to_string()
                .into_bytes(),
            t,
            frame_names: model.frames.iter().map(|f| f.name.clone()).collect(),
        }
    }

    /// Writes the parameters and metrics as metadata, closes the file, and reports the first
    /// write error, if any.
    pub fn finish(
        mut self,
        parameters: BTreeMap<String, String>,
        metrics: &Metrics,
    ) -> Result<(), IoError> {
        let m = serde_json::to_value(metrics).expect("metrics serialise");
        let mut flat = BTreeMap::new();
        if let Value::Object(map) = m {
            for (k, v) in map {
                flat.insert(k, v.to_string());
            }
        }
        self.send_batch();
        for (name, metadata) in [("parameters", parameters), ("metrics", flat)] {
            let name = name.into();
            self.writer
                .send(Job::Metadata(mcap::records::Metadata { name, metadata }));
        }
        // Hanging up ends the thread's queue: it writes what is left and closes the file.
        self.writer.finish()
    }
}

impl Drop for McapRecorder {
    /// A recorder dropped without `finish` (a run that stopped early) still closes its file
    /// before it is gone, as the MCAP writer itself does.
    fn drop(&mut self) {
        self.send_batch();
        let _ = self.writer.finish();
    }
}

impl Recorder for McapRecorder {
    fn record(&mut self, s: &Sample) {
        if !self.writer.is_open() {
            return;
        }
        if !self.scene_written {
            let scene = Self::scene(s.model, s.layout, s.t);
            self.writer.send(scene);
            self.scene_written = true;
        }
        self.batch.next().fill(s);
        if self.batch.len >= TICKS_PER_BATCH {
            self.send_batch();
        }
    }
}

/// Writes the main time series as CSV: one row per sample, SI units in the column names, then
/// the full state as `q:<coordinate>` and `v:<coordinate>` columns (shortest round-trip
/// decimals, so exact). A run restarts from row k with `[initial] type = "state"`, `time`, `q`
/// and `v` from that row, and `torques` from row k − 1 (the torques held into instant k; log at
/// the control rate for that).
///
/// The simulation thread copies each row's numbers into a batch; a [`WriterThread`] formats
/// them and writes the file (the decimals were most of the CSV's cost, on the simulation
/// thread).
pub struct CsvRecorder {
    header_sent: bool,
    /// The rows being filled.
    batch: RowBatch,
    writer: WriterThread<CsvJob, RowBatch>,
}

/// What the CSV's writer thread is asked to write.
enum CsvJob {
    /// The header line, with its newline.
    Header(String),
    Rows(RowBatch),
}

/// Rows for the CSV's writer thread: `width` numbers a row, in column order.
#[derive(Default)]
struct RowBatch {
    values: Vec<f64>,
    width: usize,
}

impl RowBatch {
    fn rows(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }
}

/// Rows per batch: ten at the default 100 Hz, as the MCAP log's ticks.
const ROWS_PER_BATCH: usize = 10;

/// The CSV's writer thread: writes every job in order, then flushes the file when the
/// recorder hangs up. Stops at the first error, which `finish` reports.
fn write_csv(
    mut out: BufWriter<File>,
    path: &Path,
    jobs: Receiver<CsvJob>,
    free: Sender<RowBatch>,
) -> Result<(), IoError> {
    let mut line = String::new();
    let mut digits = zmij::Buffer::new();
    for job in jobs {
        match job {
            CsvJob::Header(header) => out.write_all(header.as_bytes()),
            CsvJob::Rows(mut batch) => {
                let mut written = Ok(());
                for row in batch.values.chunks(batch.width.max(1)) {
                    line.clear();
                    for &x in row {
                        line.push_str(digits.format(x));
                        line.push(',');
                    }
                    line.pop();
                    line.push('\n');
                    written = out.write_all(line.as_bytes());
                    if written.is_err() {
                        break;
                    }
                }
                batch.values.clear();
                // The recorder may have finished already; the batch is then simply dropped.
                let _ = free.send(batch);
                written
            }
        }
        .map_err(|e| file_error(path, e))?;
    }
    out.flush().map_err(|e| file_error(path, e))
}

impl CsvRecorder {
    /// Creates `path`.
    pub fn create(path: &Path) -> Result<Self, IoError> {
        let file = File::create(path).map_err(|e| file_error(path, e))?;
        // 256 KiB: a few hundred rows per write call instead of a few.
        let out = BufWriter::with_capacity(1 << 18, file);
        let owned = path.to_path_buf();
        let writer = WriterThread::spawn("csv-writer", path, move |jobs, free| {
            write_csv(out, &owned, jobs, free)
        })?;
        Ok(Self {
            header_sent: false,
            batch: RowBatch::default(),
            writer,
        })
    }

    /// Hands the filled rows to the writer thread and starts an emptied batch.
    fn send_batch(&mut self) {
        if self.batch.values.is_empty() {
            return;
        }
        let next = self.writer.recycled();
        let full = std::mem::replace(&mut self.batch, next);
        self.writer.send(CsvJob::Rows(full));
    }

    /// Writes what is left, flushes the file and reports the first write error, if any.
    pub fn finish(mut self) -> Result<(), IoError> {
        self.send_batch();
        self.writer.finish()
    }

    fn header(model: &Model, layout: &VehicleLayout) -> String {
        let mut h: Vec<String> = [
            "t_s",
            "x_m",
            "y_m",
            "z_m",
            "vx_mps",
            "vy_mps",
            "vz_mps",
            "ax_mps2",
            "ay_mps2",
            "az_mps2",
            "roll_rad",
            "pitch_rad",
            "yaw_rad",
            "roll_rate_radps",
            "pitch_rate_radps",
            "yaw_rate_radps",
            "roll_acc_radps2",
            "pitch_acc_radps2",
            "yaw_acc_radps2",
            "ref_x_m",
            "ref_y_m",
            "ref_z_m",
            "ref_yaw_rad",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let n = layout.rotors.len();
        for i in 1..=n {
            h.push(format!("omega{i}_radps"));
        }
        for i in 1..=n {
            h.push(format!("cm{i}_Nm"));
        }
        for part in ["height", "roll", "pitch", "yaw"] {
            for i in 1..=n {
                h.push(format!("cm{i}_{part}_Nm"));
            }
        }
        for hinge in layout.hinges() {
            h.push(format!("{}_rad", model.bodies[hinge.body].joint_name));
        }
        // The full state, so that a run can restart from any row (`[initial] q`, `v`).
        let (q, v) = model.coordinate_names();
        h.extend(q.iter().map(|n| format!("q:{n}")));
        h.extend(v.iter().map(|n| format!("v:{n}")));
        h.join(",")
    }
}

impl Drop for CsvRecorder {
    /// A recorder dropped without `finish` (a run that stopped early) still writes its rows
    /// and closes its file before it is gone.
    fn drop(&mut self) {
        self.send_batch();
        let _ = self.writer.finish();
    }
}

impl Recorder for CsvRecorder {
    fn record(&mut self, s: &Sample) {
        if !self.writer.is_open() {
            return;
        }
        if !self.header_sent {
            let header = Self::header(s.model, s.layout) + "\n";
            self.writer.send(CsvJob::Header(header));
            self.header_sent = true;
        }
        let m = s.measurement;
        let r = s.reference;
        let row = &mut self.batch.values;
        let start = row.len();
        row.push(s.t);
        for v in [
            m.pos, m.vel, m.acc, m.euler[0], m.euler[1], m.euler[2], r.pos[0],
        ] {
            row.extend_from_slice(v.as_slice());
        }
        row.push(r.yaw[0]);
        for x in [
            &m.rotor_speed,
            &s.torques.total,
            &s.torques.height,
            &s.torques.roll,
            &s.torques.pitch,
            &s.torques.yaw,
        ] {
            row.extend_from_slice(x);
        }
        row.extend(s.layout.hinges().map(|h| s.q[h.idx_q]));
        row.extend_from_slice(s.q.as_slice());
        row.extend_from_slice(s.v.as_slice());
        self.batch.width = row.len() - start;
        if self.batch.rows() >= ROWS_PER_BATCH {
            self.send_batch();
        }
    }
}

/// Sends each sample to several recorders.
pub struct Tee<'a>(pub Vec<&'a mut dyn Recorder>);

impl Recorder for Tee<'_> {
    fn record(&mut self, s: &Sample) {
        for r in self.0.iter_mut() {
            r.record(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadsim_core::scenario::Prepared;

    /// The prepared scenario of the TOML `text`.
    fn prepared(text: &str) -> Prepared {
        let scenario = crate::scenario_file::parse(text, "test").expect("valid scenario");
        Prepared::new(&scenario).expect("prepares")
    }

    /// A fresh folder for this process's files of one test, `tag`.
    fn scratch(tag: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("quadsim-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// The messages of an MCAP file, in file order, as (topic, sequence, log time).
    fn messages(path: &Path) -> Vec<(String, u32, u64)> {
        let bytes = std::fs::read(path).expect("log written");
        mcap::MessageStream::new(&bytes)
            .expect("a valid MCAP file")
            .map(|m| {
                let m = m.expect("a readable message");
                (m.channel.topic.clone(), m.sequence, m.log_time)
            })
            .collect()
    }

    #[test]
    fn every_message_reaches_the_file_through_the_writer_thread_finished_or_dropped() {
        let text =
            "[vehicle]\nblade_structure = { type = \"rigid\" }\n[aero]\nmodel = \"simple\"\n\
                    [simulation]\nduration = 0.3\n";
        let (prepared, dir) = (prepared(text), scratch("mcap"));
        for finish in [true, false] {
            let path = dir.join(format!("run-{finish}.mcap"));
            let mut rec = McapRecorder::create(&path, text).expect("created");
            let metrics = prepared.run(&mut rec, &mut |_| {});
            if finish {
                rec.finish(BTreeMap::new(), &metrics).expect("finished");
            } else {
                // A run that stops early drops its recorder: the file must still be complete.
                drop(rec);
            }
            let all = messages(&path);
            // 100 Hz logging over 0.3 s: the samples at 0, 0.01, ..., 0.3 s, five channels
            // each, and the scene once; far more than one batch.
            let ticks = all.iter().filter(|(t, ..)| t == "/tf").count();
            assert_eq!(ticks, 31, "finish = {finish}");
            for topic in ["/reference", "/state", "/control", "/aero"] {
                assert_eq!(all.iter().filter(|(t, ..)| t == topic).count(), ticks);
            }
            assert_eq!(all.iter().filter(|(t, ..)| t == "/scene").count(), 1);
            let sequences: Vec<u32> = all.iter().map(|m| m.1).collect();
            assert_eq!(sequences, (1..=all.len() as u32).collect::<Vec<_>>());
            assert!(
                all.windows(2).all(|w| w[0].2 <= w[1].2),
                "log times in order"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn every_csv_row_reaches_the_file_through_the_writer_thread_finished_or_dropped() {
        let text = "[simulation]\nduration = 0.3\n";
        let (prepared, dir) = (prepared(text), scratch("csv"));
        for finish in [true, false] {
            let path = dir.join(format!("run-{finish}.csv"));
            let mut rec = CsvRecorder::create(&path).expect("created");
            prepared.run(&mut rec, &mut |_| {});
            if finish {
                rec.finish().expect("finished");
            } else {
                drop(rec);
            }
            let text = std::fs::read_to_string(&path).expect("written");
            let lines: Vec<&str> = text.lines().collect();
            // The header, then the samples at 0, 0.01, ..., 0.3 s: three batches and a part.
            assert_eq!(lines.len(), 32, "finish = {finish}");
            let width = lines[0].split(',').count();
            for (k, line) in lines[1..].iter().enumerate() {
                let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
                assert_eq!(row.len(), width, "row {k}");
                // In order and none lost: row k is the sample at k / 100 Hz.
                assert!(
                    (row[0] - 0.01 * k as f64).abs() < 1e-12,
                    "row {k}: t = {}",
                    row[0]
                );
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_csv_write_error_comes_back_from_finish_naming_the_file() {
        // /dev/full takes the open and fails every write with ENOSPC (Linux).
        let path = Path::new("/dev/full");
        if !path.exists() {
            return;
        }
        let prepared = prepared("[simulation]\nduration = 0.05\n");
        let mut rec = CsvRecorder::create(path).expect("created");
        prepared.run(&mut rec, &mut |_| {});
        let e = rec.finish().expect_err("a full device");
        assert!(e.to_string().contains("/dev/full"), "{e}");
    }
}
