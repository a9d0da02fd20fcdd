//! The HDF5 output database writer ([`OdbWriter`]): `/VTKHDF` for ParaView plus `/odb` for
//! everything else, written incrementally.
//!
//! # Why the layout looks like this
//!
//! * **Frames are stacked, not one group per frame.** Each step keeps one dataset per field
//!   with the frame as the first, growable dimension (`/odb/steps/<step>/frames/U` is
//!   `n_frames × n_nodes × 3`). Appending a frame resizes the datasets and writes one new
//!   chunk row; no group or attribute is created per frame, so the metadata does not grow
//!   with the frame count, a field at a frame is one hyperslab read and a node's history
//!   over the frames is another. Chunks hold one frame (capped at [`CHUNK_TARGET_VALUES`]
//!   values, 512 KiB, below HDF5's default 1 MiB chunk cache), so a frame write touches
//!   only the chunks of that frame.
//! * **Unwritten values read as NaN.** Field datasets are created with fill value NaN: a
//!   field missing from one frame, or first written in a later frame, leaves NaN in the
//!   frames that lacked it, at no storage cost (HDF5 does not allocate unwritten chunks).
//! * **`/VTKHDF` follows the VTKHDF specification, version 2.0, UnstructuredGrid with
//!   temporal data** (docs.vtk.org, "VTKHDF File Format": `Version`, `Type`,
//!   `NumberOfPoints`, `NumberOfCells`, `NumberOfConnectivityIds`, `Points`, `Types`,
//!   `Connectivity`, `Offsets`, `PointData`, `CellData`, `Steps` with the `NSteps` attribute
//!   and `Values`, `PartOffsets`, `NumberOfParts`, `PointOffsets`, `CellOffsets`,
//!   `ConnectivityIdOffsets`, `PointDataOffsets/<name>`, `CellDataOffsets/<name>`). The
//!   geometry is written once and reused by every time step (all geometry offsets 0, as
//!   VTK's own `vtkHDFWriter` does for static meshes); each field array grows by one mesh's
//!   worth of rows per time step and its offset for step `k` is `k × n_points` (or
//!   `k × n_cells`). VTK time steps are the frames of all analysis steps, valued by total
//!   time; a frame whose total time does not exceed the last one written (frame 0 of a step,
//!   which repeats the end of the previous step) is kept in `/odb` only.
//! * **Flushed after every frame and after the history samples of every increment**
//!   ([`hdf5::File::flush`], from [`OutputWriter::flush`]), so a killed
//!   run leaves a file with every converged increment. The default (oldest) file format is
//!   used on purpose: it has no "file open for writing" flag, so such a file opens normally.

use super::vtk::{vtk_cell_for, VTK_FROM_ABAQUS_TENSOR};
use super::{
    ElementField, ElementVariable, EnergyTotals, Frame, HistoryRecord, HistoryRegion, NodalField,
    NodalVariable, OutputError, OutputWriter, StepMeta, StepStatistics,
};
use crate::deck::source::SourceMap;
use crate::model::mesh::{Mesh, Set};
use hdf5::types::{FixedAscii, VarLenUnicode};
use hdf5::{Dataset, Extent, File, Group, H5Type, Hyperslab, SimpleExtents, SliceOrIndex};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Version of the `/odb` layout (attribute `/odb/layout_version`); the major number changes
/// when a reader of the previous layout would misread the file.
pub const ODB_LAYOUT_VERSION: [i64; 2] = [1, 0];
/// VTKHDF version written to `/VTKHDF/Version` (2.0 introduced temporal data).
pub const VTKHDF_VERSION: [i64; 2] = [2, 0];
/// Values per chunk (f64: 512 KiB), below HDF5's default 1 MiB chunk cache.
pub const CHUNK_TARGET_VALUES: usize = 64 * 1024;
/// Rows per chunk of history series and per-step tables.
const SERIES_CHUNK_ROWS: usize = 1024;

/// What the run was, for `/odb/provenance` and `/odb/deck`.
#[derive(Clone, Copy, Debug)]
pub struct RunInfo<'a> {
    /// `std::env::args()` of the run.
    pub command_line: &'a [String],
    /// The deck files as read (main file and includes), stored verbatim in `/odb/deck`.
    pub sources: Option<&'a SourceMap>,
}

/// Writes one run's results to one HDF5 file. See the module docs for the layout and
/// `docs/odb.md` for every dataset.
pub struct OdbWriter {
    path: PathBuf,
    file: File,
    node_count: usize,
    element_count: usize,
    /// Dense element index of each VTK cell, in VTK cell order.
    vtk_cell_elements: Vec<u32>,
    open_step: Option<OpenStep>,
    step_names: Vec<String>,
    vtk: VtkTimeline,
    history_group: Group,
    history: HashMap<String, Dataset>,
    energy: Option<EnergyDatasets>,
    stats: StatsTable,
}

struct OpenStep {
    name: String,
    group: Group,
    frames: Group,
    frame_count: usize,
    step_time: Dataset,
    total_time: Dataset,
    increment: Dataset,
    nodal: HashMap<NodalVariable, Dataset>,
    element: HashMap<ElementVariable, ElementDatasets>,
}

struct ElementDatasets {
    integration_points: usize,
    at_points: Dataset,
    element_mean: Dataset,
}

/// `/VTKHDF/Steps` and the growing field arrays.
struct VtkTimeline {
    steps: Group,
    point_data: Group,
    cell_data: Group,
    point_data_offsets: Group,
    cell_data_offsets: Group,
    step_count: usize,
    last_time: Option<f64>,
    point_count: usize,
    cell_count: usize,
    /// Per-step geometry tables, all appended with the same value each step.
    values: Dataset,
    geometry_offsets: Vec<(Dataset, i64)>,
    point_arrays: HashMap<NodalVariable, (Dataset, Dataset)>,
    cell_arrays: HashMap<ElementVariable, (Dataset, Dataset)>,
    /// Arrays written once (labels) whose offset is 0 in every step.
    static_offsets: Vec<Dataset>,
}

struct EnergyDatasets {
    time: Dataset,
    values: Vec<Dataset>,
}

struct StatsTable {
    step_name: Dataset,
    increments: Dataset,
    cutbacks: Dataset,
    newton_iterations: Dataset,
    wall_time_seconds: Dataset,
    rows: usize,
}

/// Attach the file, action and object to an HDF5 error.
trait At<T> {
    fn at(self, file: &Path, action: &'static str, object: &str) -> Result<T, OutputError>;
}

impl<T> At<T> for hdf5::Result<T> {
    fn at(self, file: &Path, action: &'static str, object: &str) -> Result<T, OutputError> {
        self.map_err(|source| OutputError::Hdf5 {
            action,
            object: object.to_string(),
            file: file.to_path_buf(),
            source,
        })
    }
}

/// A name usable as an HDF5 link: `/` is escaped as `%2F` (the display name is kept in the
/// `name` attribute), `.` alone is refused.
fn link_name(name: &str) -> Result<String, OutputError> {
    if name.is_empty() || name == "." {
        return Err(OutputError::InvalidName {
            name: name.to_string(),
            reason: "HDF5 link names must not be empty or `.`",
        });
    }
    Ok(name.replace('%', "%25").replace('/', "%2F"))
}

fn unicode(text: &str) -> VarLenUnicode {
    // Deck text never holds NUL in practice; replace it rather than fail a run's output.
    let clean = text.replace('\0', "\u{FFFD}");
    clean.parse::<VarLenUnicode>().unwrap_or_default()
}

fn chunk_rows(row_values: usize) -> usize {
    (CHUNK_TARGET_VALUES / row_values.max(1)).max(1)
}

/// A dataset whose first dimension grows (starting at `rows`), chunked by `chunk`.
fn create_growing<T: H5Type>(
    group: &Group,
    name: &str,
    rows: usize,
    tail: &[usize],
    chunk: &[usize],
    fill: Option<T>,
) -> hdf5::Result<Dataset> {
    let mut extents = vec![Extent::resizable(rows)];
    extents.extend(tail.iter().map(|&n| Extent::fixed(n)));
    let mut builder = group
        .new_dataset::<T>()
        .shape(SimpleExtents::from_vec(extents))
        .chunk(chunk.iter().map(|&c| c.max(1)).collect::<Vec<_>>());
    if let Some(fill) = fill {
        builder = builder.fill_value(fill);
    }
    builder.create(name)
}

fn slab(parts: Vec<SliceOrIndex>) -> Hyperslab {
    Hyperslab::from(parts)
}

/// Append one value to a 1-D growing dataset whose current length is `row`.
fn append_scalar<T: H5Type>(ds: &Dataset, row: usize, value: T) -> hdf5::Result<()> {
    ds.resize(row + 1)?;
    ds.write_slice(&[value][..], slab(vec![SliceOrIndex::from(row..row + 1)]))
}

fn write_string_attr(group: &Group, name: &str, value: &str) -> hdf5::Result<()> {
    group
        .new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&unicode(value))
}

fn write_string_list_attr(group: &Group, name: &str, values: &[String]) -> hdf5::Result<()> {
    let list: Vec<VarLenUnicode> = values.iter().map(|v| unicode(v)).collect();
    group
        .new_attr::<VarLenUnicode>()
        .shape(list.len())
        .create(name)?
        .write_raw(&list)
}

fn write_dataset_string_attr(ds: &Dataset, name: &str, value: &str) -> hdf5::Result<()> {
    ds.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&unicode(value))
}

/// A fixed-size dataset from flat row-major values.
fn write_table<T: H5Type>(
    group: &Group,
    name: &str,
    shape: &[usize],
    values: &[T],
) -> hdf5::Result<Dataset> {
    let ds = group
        .new_dataset::<T>()
        .shape(shape.to_vec())
        .create(name)?;
    if !values.is_empty() {
        ds.write_raw(values)?;
    }
    Ok(ds)
}

/// The mean over an element's integration points of each component, skipping NaN (points
/// a lower-order element does not have). `values` is `n_elements × n_ip × n_comp`.
fn element_means(values: &[f64], n_ip: usize, n_comp: usize) -> Vec<f64> {
    let per_element = n_ip * n_comp;
    let n_elem = values.len().checked_div(per_element).unwrap_or(0);
    let mut means = vec![f64::NAN; n_elem * n_comp];
    for e in 0..n_elem {
        for c in 0..n_comp {
            let (mut sum, mut count) = (0.0, 0usize);
            for p in 0..n_ip {
                let v = values[e * per_element + p * n_comp + c];
                if !v.is_nan() {
                    sum += v;
                    count += 1;
                }
            }
            if count > 0 {
                means[e * n_comp + c] = sum / count as f64;
            }
        }
    }
    means
}

/// UTC date as ISO 8601 from the system clock (days-to-civil: H. Hinnant's algorithm).
fn utc_now_iso8601() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_default()
}

/// Mark the file's descriptor close-on-exec. HDF5 opens it without `O_CLOEXEC`, so a child
/// process started while the ODB is being written (a test binary running `tread` beside an
/// in-process run, a user's driver script) would inherit it, and with it HDF5's lock: a
/// reader opening the finished ODB then fails with EAGAIN although the writer has closed it.
/// Best effort: a driver without a plain descriptor (not sec2) keeps the HDF5 default.
fn close_on_exec(file: &File) {
    let mut handle: *mut std::ffi::c_void = std::ptr::null_mut();
    // SAFETY: `file.id()` is a valid open file id for the call; with the default (sec2)
    // driver H5Fget_vfd_handle stores a pointer to the driver's `int` descriptor, which lives
    // as long as the file is open; it is read once here, while `file` is borrowed.
    unsafe {
        let status =
            hdf5_sys::h5f::H5Fget_vfd_handle(file.id(), hdf5_sys::h5p::H5P_DEFAULT, &mut handle);
        if status < 0 || handle.is_null() {
            return;
        }
        let fd = *(handle as *const libc::c_int);
        let flags = libc::fcntl(fd, libc::F_GETFD);
        if flags >= 0 {
            libc::fcntl(fd, libc::F_SETFD, flags | libc::FD_CLOEXEC);
        }
    }
}

impl OdbWriter {
    /// Create (truncate) `path` and write the model, deck, provenance and the static part of
    /// `/VTKHDF`. The file is flushed before returning.
    pub fn create(path: &Path, mesh: &Mesh, run: &RunInfo<'_>) -> Result<OdbWriter, OutputError> {
        let p = path;
        let file = File::create(path).at(p, "create", "file")?;
        close_on_exec(&file);
        let odb = file.create_group("odb").at(p, "create", "/odb")?;
        odb.new_attr::<i64>()
            .shape(2)
            .create("layout_version")
            .and_then(|a| a.write_raw(&ODB_LAYOUT_VERSION))
            .at(p, "write", "/odb@layout_version")?;
        write_model(p, &odb, mesh)?;
        write_deck(p, &odb, run)?;
        write_provenance(p, &odb, run)?;
        odb.create_group("steps").at(p, "create", "/odb/steps")?;
        let history_group = odb
            .create_group("history")
            .at(p, "create", "/odb/history")?;
        let stats = StatsTable::create(p, &odb)?;
        let (vtk, vtk_cell_elements) = VtkTimeline::create(p, &file, mesh)?;
        odb.new_dataset::<u32>()
            .shape(vtk_cell_elements.len())
            .create("model/vtk_cell_element_indices")
            .and_then(|ds| ds.write_raw(&vtk_cell_elements).map(|_| ds))
            .at(p, "write", "/odb/model/vtk_cell_element_indices")?;
        file.flush().at(p, "flush", "file")?;
        Ok(OdbWriter {
            path: path.to_path_buf(),
            file,
            node_count: mesh.nodes.len(),
            element_count: mesh.elements.len(),
            vtk_cell_elements,
            open_step: None,
            step_names: Vec::new(),
            vtk,
            history_group,
            history: HashMap::new(),
            energy: None,
            stats,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn flush(&self) -> Result<(), OutputError> {
        self.file.flush().at(&self.path, "flush", "file")
    }

    fn check_frame(&self, step: &OpenStep, frame: &Frame<'_>) -> Result<(), OutputError> {
        for field in frame.nodal {
            if field.values.len() != self.node_count {
                return Err(OutputError::FieldShape {
                    field: field.variable.name(),
                    step: step.name.clone(),
                    frame: step.frame_count,
                    expected: self.node_count,
                    got: field.values.len(),
                    layout: "one 3-vector per node".into(),
                });
            }
        }
        for field in frame.element {
            let n_comp = field.variable.component_count();
            let expected = self.element_count * field.integration_points * n_comp;
            if field.values.len() != expected || field.integration_points == 0 {
                return Err(OutputError::FieldShape {
                    field: field.variable.name(),
                    step: step.name.clone(),
                    frame: step.frame_count,
                    expected,
                    got: field.values.len(),
                    layout: format!(
                        "{} elements × {} integration points × {n_comp} components",
                        self.element_count, field.integration_points
                    ),
                });
            }
            if let Some(existing) = step.element.get(&field.variable) {
                if existing.integration_points != field.integration_points {
                    return Err(OutputError::IntegrationPointsChanged {
                        field: field.variable.name(),
                        step: step.name.clone(),
                        expected: existing.integration_points,
                        got: field.integration_points,
                    });
                }
            }
        }
        Ok(())
    }
}

fn write_model(p: &Path, odb: &Group, mesh: &Mesh) -> Result<(), OutputError> {
    let model = odb.create_group("model").at(p, "create", "/odb/model")?;
    let nodes = model
        .create_group("nodes")
        .at(p, "create", "/odb/model/nodes")?;
    let n = mesh.nodes.len();
    write_table(&nodes, "labels", &[n], &mesh.nodes.labels).at(
        p,
        "write",
        "/odb/model/nodes/labels",
    )?;
    let coords: Vec<f64> = mesh.nodes.coords.iter().flatten().copied().collect();
    write_table(&nodes, "coordinates", &[n, 3], &coords).at(
        p,
        "write",
        "/odb/model/nodes/coordinates",
    )?;

    let elements = model
        .create_group("elements")
        .at(p, "create", "/odb/model/elements")?;
    let els = &mesh.elements;
    write_table(&elements, "labels", &[els.len()], &els.labels).at(
        p,
        "write",
        "/odb/model/elements/labels",
    )?;
    for (element_type, count) in els.count_by_type() {
        let name = element_type.name();
        let object = format!("/odb/model/elements/{name}");
        let block = elements.create_group(name).at(p, "create", &object)?;
        let per = element_type.node_count();
        let mut labels = Vec::with_capacity(count);
        let mut indices = Vec::with_capacity(count);
        let mut node_indices = Vec::with_capacity(count * per);
        for e in 0..els.len() {
            if els.types[e] == element_type {
                labels.push(els.labels[e]);
                indices.push(e as u32);
                node_indices.extend_from_slice(els.nodes(e as u32));
            }
        }
        let node_labels: Vec<u32> = node_indices
            .iter()
            .map(|&i| mesh.nodes.labels[i as usize])
            .collect();
        write_table(&block, "labels", &[count], &labels).at(p, "write", &object)?;
        write_table(&block, "element_indices", &[count], &indices).at(p, "write", &object)?;
        write_table(&block, "connectivity", &[count, per], &node_labels).at(p, "write", &object)?;
        write_table(&block, "node_indices", &[count, per], &node_indices)
            .at(p, "write", &object)?;
    }
    write_sets(p, &model, "nsets", &mesh.nsets.sets, &mesh.nodes.labels)?;
    write_sets(p, &model, "elsets", &mesh.elsets.sets, &els.labels)?;
    Ok(())
}

fn write_sets(
    p: &Path,
    model: &Group,
    kind: &str,
    sets: &[Set],
    labels: &[u32],
) -> Result<(), OutputError> {
    let object = format!("/odb/model/{kind}");
    let group = model.create_group(kind).at(p, "create", &object)?;
    for set in sets {
        let link = link_name(&set.name)?;
        let members: Vec<u32> = set.members.iter().map(|&m| labels[m as usize]).collect();
        let object = format!("/odb/model/{kind}/{link}");
        let ds = write_table(&group, &link, &[members.len()], &members).at(p, "write", &object)?;
        write_dataset_string_attr(&ds, "name", &set.name).at(p, "write", &object)?;
    }
    Ok(())
}

fn write_deck(p: &Path, odb: &Group, run: &RunInfo<'_>) -> Result<(), OutputError> {
    let deck = odb.create_group("deck").at(p, "create", "/odb/deck")?;
    let Some(sources) = run.sources else {
        return Ok(());
    };
    let mut paths = Vec::new();
    for (index, (_, source)) in sources.files().enumerate() {
        let name = format!("{index:03}");
        let object = format!("/odb/deck/{name}");
        let ds = deck
            .new_dataset::<VarLenUnicode>()
            .create(name.as_str())
            .and_then(|ds| ds.write_scalar(&unicode(&source.text)).map(|_| ds))
            .at(p, "write", &object)?;
        let path = source.path.display().to_string();
        write_dataset_string_attr(&ds, "path", &path).at(p, "write", &object)?;
        let included_from = source
            .included_from
            .map(|span| sources.location(span))
            .unwrap_or_default();
        write_dataset_string_attr(&ds, "included_from", &included_from).at(p, "write", &object)?;
        paths.push(path);
    }
    write_string_list_attr(&deck, "paths", &paths).at(p, "write", "/odb/deck@paths")?;
    Ok(())
}

fn write_provenance(p: &Path, odb: &Group, run: &RunInfo<'_>) -> Result<(), OutputError> {
    let group = odb
        .create_group("provenance")
        .at(p, "create", "/odb/provenance")?;
    let cwd = std::env::current_dir()
        .map(|d| d.display().to_string())
        .unwrap_or_default();
    let attrs = [
        ("tread_version", env!("CARGO_PKG_VERSION").to_string()),
        ("date", utc_now_iso8601()),
        ("host", host_name()),
        ("working_directory", cwd),
    ];
    for (name, value) in attrs {
        write_string_attr(&group, name, &value).at(p, "write", "/odb/provenance")?;
    }
    write_string_list_attr(&group, "command_line", run.command_line).at(
        p,
        "write",
        "/odb/provenance@command_line",
    )?;
    Ok(())
}

impl StatsTable {
    fn create(p: &Path, odb: &Group) -> Result<StatsTable, OutputError> {
        let group = odb.create_group("stats").at(p, "create", "/odb/stats")?;
        let chunk = [SERIES_CHUNK_ROWS];
        let u32_column = |name: &str| {
            create_growing::<u32>(&group, name, 0, &[], &chunk, None).at(
                p,
                "create",
                &format!("/odb/stats/{name}"),
            )
        };
        Ok(StatsTable {
            step_name: create_growing::<VarLenUnicode>(&group, "step_name", 0, &[], &chunk, None)
                .at(p, "create", "/odb/stats/step_name")?,
            increments: u32_column("increments")?,
            cutbacks: u32_column("cutbacks")?,
            newton_iterations: u32_column("newton_iterations")?,
            wall_time_seconds: create_growing::<f64>(
                &group,
                "wall_time_seconds",
                0,
                &[],
                &chunk,
                None,
            )
            .at(p, "create", "/odb/stats/wall_time_seconds")?,
            rows: 0,
        })
    }

    fn append(&mut self, p: &Path, step: &str, stats: &StepStatistics) -> Result<(), OutputError> {
        let row = self.rows;
        append_scalar(&self.step_name, row, unicode(step)).at(
            p,
            "append",
            "/odb/stats/step_name",
        )?;
        append_scalar(&self.increments, row, stats.increments).at(
            p,
            "append",
            "/odb/stats/increments",
        )?;
        append_scalar(&self.cutbacks, row, stats.cutbacks).at(
            p,
            "append",
            "/odb/stats/cutbacks",
        )?;
        append_scalar(&self.newton_iterations, row, stats.newton_iterations).at(
            p,
            "append",
            "/odb/stats/newton_iterations",
        )?;
        append_scalar(&self.wall_time_seconds, row, stats.wall_time_seconds).at(
            p,
            "append",
            "/odb/stats/wall_time_seconds",
        )?;
        self.rows += 1;
        Ok(())
    }
}

impl VtkTimeline {
    /// Write the static `/VTKHDF` mesh and create the empty `Steps` tables.
    fn create(p: &Path, file: &File, mesh: &Mesh) -> Result<(VtkTimeline, Vec<u32>), OutputError> {
        let root = file.create_group("VTKHDF").at(p, "create", "/VTKHDF")?;
        root.new_attr::<i64>()
            .shape(2)
            .create("Version")
            .and_then(|a| a.write_raw(&VTKHDF_VERSION))
            .at(p, "write", "/VTKHDF@Version")?;
        // The specification's examples store `Type` as a fixed-length ASCII string.
        let type_name = FixedAscii::<16>::from_ascii(b"UnstructuredGrid").map_err(|_| {
            OutputError::InvalidName {
                name: "UnstructuredGrid".into(),
                reason: "not ASCII",
            }
        })?;
        root.new_attr::<FixedAscii<16>>()
            .create("Type")
            .and_then(|a| a.write_scalar(&type_name))
            .at(p, "write", "/VTKHDF@Type")?;

        let els = &mesh.elements;
        let mut cell_elements = Vec::with_capacity(els.len());
        let mut types = Vec::with_capacity(els.len());
        let mut connectivity: Vec<i64> = Vec::with_capacity(els.conn.len());
        let mut offsets: Vec<i64> = Vec::with_capacity(els.len() + 1);
        offsets.push(0);
        for e in 0..els.len() {
            let Some(mapping) = vtk_cell_for(els.types[e]) else {
                continue;
            };
            let nodes = els.nodes(e as u32);
            connectivity.extend(mapping.abaqus_position.iter().map(|&i| i64::from(nodes[i])));
            offsets.push(connectivity.len() as i64);
            types.push(mapping.cell_type.code());
            cell_elements.push(e as u32);
        }
        let (n_points, n_cells) = (mesh.nodes.len(), cell_elements.len());
        let points: Vec<f64> = mesh.nodes.coords.iter().flatten().copied().collect();
        let counts = [
            ("NumberOfPoints", n_points as i64),
            ("NumberOfCells", n_cells as i64),
            ("NumberOfConnectivityIds", connectivity.len() as i64),
        ];
        for (name, count) in counts {
            write_table(&root, name, &[1], &[count]).at(p, "write", &format!("/VTKHDF/{name}"))?;
        }
        write_table(&root, "Points", &[n_points, 3], &points).at(p, "write", "/VTKHDF/Points")?;
        write_table(&root, "Types", &[n_cells], &types).at(p, "write", "/VTKHDF/Types")?;
        write_table(&root, "Connectivity", &[connectivity.len()], &connectivity).at(
            p,
            "write",
            "/VTKHDF/Connectivity",
        )?;
        write_table(&root, "Offsets", &[offsets.len()], &offsets).at(
            p,
            "write",
            "/VTKHDF/Offsets",
        )?;

        let point_data = root
            .create_group("PointData")
            .at(p, "create", "/VTKHDF/PointData")?;
        let cell_data = root
            .create_group("CellData")
            .at(p, "create", "/VTKHDF/CellData")?;
        let steps = root
            .create_group("Steps")
            .at(p, "create", "/VTKHDF/Steps")?;
        steps
            .new_attr::<i64>()
            .create("NSteps")
            .and_then(|a| a.write_scalar(&0i64))
            .at(p, "write", "/VTKHDF/Steps@NSteps")?;
        let point_data_offsets = steps.create_group("PointDataOffsets").at(
            p,
            "create",
            "/VTKHDF/Steps/PointDataOffsets",
        )?;
        let cell_data_offsets = steps.create_group("CellDataOffsets").at(
            p,
            "create",
            "/VTKHDF/Steps/CellDataOffsets",
        )?;
        let table = |name: &str| {
            create_growing::<i64>(&steps, name, 0, &[], &[SERIES_CHUNK_ROWS], None).at(
                p,
                "create",
                &format!("/VTKHDF/Steps/{name}"),
            )
        };
        let values = create_growing::<f64>(&steps, "Values", 0, &[], &[SERIES_CHUNK_ROWS], None)
            .at(p, "create", "/VTKHDF/Steps/Values")?;
        let geometry_offsets = vec![
            (table("PartOffsets")?, 0),
            (table("NumberOfParts")?, 1),
            (table("PointOffsets")?, 0),
            (table("CellOffsets")?, 0),
            (table("ConnectivityIdOffsets")?, 0),
        ];

        // Labels as static arrays (offset 0 in every step): ParaView shows them on picking.
        let node_labels: Vec<i64> = mesh.nodes.labels.iter().map(|&l| i64::from(l)).collect();
        write_table(&point_data, "node_label", &[n_points], &node_labels).at(
            p,
            "write",
            "/VTKHDF/PointData/node_label",
        )?;
        let element_labels: Vec<i64> = cell_elements
            .iter()
            .map(|&e| i64::from(els.labels[e as usize]))
            .collect();
        write_table(&cell_data, "element_label", &[n_cells], &element_labels).at(
            p,
            "write",
            "/VTKHDF/CellData/element_label",
        )?;
        let static_offsets = vec![
            create_growing::<i64>(
                &point_data_offsets,
                "node_label",
                0,
                &[],
                &[SERIES_CHUNK_ROWS],
                None,
            )
            .at(p, "create", "/VTKHDF/Steps/PointDataOffsets/node_label")?,
            create_growing::<i64>(
                &cell_data_offsets,
                "element_label",
                0,
                &[],
                &[SERIES_CHUNK_ROWS],
                None,
            )
            .at(p, "create", "/VTKHDF/Steps/CellDataOffsets/element_label")?,
        ];

        let timeline = VtkTimeline {
            steps,
            point_data,
            cell_data,
            point_data_offsets,
            cell_data_offsets,
            step_count: 0,
            last_time: None,
            point_count: n_points,
            cell_count: n_cells,
            values,
            geometry_offsets,
            point_arrays: HashMap::new(),
            cell_arrays: HashMap::new(),
            static_offsets,
        };
        Ok((timeline, cell_elements))
    }

    /// A growing field array and its offsets table, created at step `k` with the earlier
    /// steps' rows left as NaN and their offsets filled in.
    fn create_array(
        p: &Path,
        data: &Group,
        offsets_group: &Group,
        name: &str,
        rows_per_step: usize,
        components: usize,
        step: usize,
    ) -> Result<(Dataset, Dataset), OutputError> {
        let object = format!("{}/{name}", data.name());
        let tail: Vec<usize> = if components == 1 {
            vec![]
        } else {
            vec![components]
        };
        let mut chunk = vec![rows_per_step.min(chunk_rows(components)).max(1)];
        chunk.extend(&tail);
        let array = create_growing::<f64>(
            data,
            name,
            step * rows_per_step,
            &tail,
            &chunk,
            Some(f64::NAN),
        )
        .at(p, "create", &object)?;
        let earlier: Vec<i64> = (0..step).map(|k| (k * rows_per_step) as i64).collect();
        let offsets =
            create_growing::<i64>(offsets_group, name, step, &[], &[SERIES_CHUNK_ROWS], None).at(
                p,
                "create",
                &format!("{}/{name}", offsets_group.name()),
            )?;
        if step > 0 {
            offsets
                .write_slice(&earlier[..], slab(vec![SliceOrIndex::from(0..step)]))
                .at(p, "write", &format!("{}/{name}", offsets_group.name()))?;
        }
        Ok((array, offsets))
    }

    /// Append one VTK time step holding the frame's nodal fields and element means.
    #[allow(clippy::needless_range_loop)] // components are permuted Abaqus -> VTK by index
    fn append(
        &mut self,
        p: &Path,
        frame: &Frame<'_>,
        element_means: &[(ElementVariable, Vec<f64>)],
        cell_elements: &[u32],
    ) -> Result<(), OutputError> {
        if self.last_time.is_some_and(|last| frame.total_time <= last) {
            return Ok(());
        }
        let k = self.step_count;
        for field in frame.nodal {
            if !self.point_arrays.contains_key(&field.variable) {
                let arrays = Self::create_array(
                    p,
                    &self.point_data,
                    &self.point_data_offsets,
                    field.variable.name(),
                    self.point_count,
                    3,
                    k,
                )?;
                self.point_arrays.insert(field.variable, arrays);
            }
        }
        for (variable, _) in element_means {
            if !self.cell_arrays.contains_key(variable) {
                let arrays = Self::create_array(
                    p,
                    &self.cell_data,
                    &self.cell_data_offsets,
                    variable.name(),
                    self.cell_count,
                    variable.component_count(),
                    k,
                )?;
                self.cell_arrays.insert(*variable, arrays);
            }
        }
        let (np, nc) = (self.point_count, self.cell_count);
        for (variable, (array, offsets)) in &self.point_arrays {
            let object = format!("/VTKHDF/PointData/{}", variable.name());
            array
                .resize(vec![(k + 1) * np, 3])
                .at(p, "resize", &object)?;
            if let Some(field) = frame.nodal.iter().find(|f| f.variable == *variable) {
                array
                    .write_slice::<_, f64, _, _>(
                        field.values,
                        slab(vec![
                            SliceOrIndex::from(k * np..(k + 1) * np),
                            SliceOrIndex::from(..),
                        ]),
                    )
                    .at(p, "write", &object)?;
            }
            append_scalar(offsets, k, (k * np) as i64).at(p, "append", &object)?;
        }
        for (variable, (array, offsets)) in &self.cell_arrays {
            let object = format!("/VTKHDF/CellData/{}", variable.name());
            let n_comp = variable.component_count();
            let mut shape = vec![(k + 1) * nc];
            if n_comp > 1 {
                shape.push(n_comp);
            }
            array.resize(shape).at(p, "resize", &object)?;
            if let Some((_, means)) = element_means.iter().find(|(v, _)| v == variable) {
                // The cells' rows with the components in VTK order, written in one hyperslab.
                let mut rows = Vec::with_capacity(nc * n_comp);
                for &e in cell_elements {
                    for vtk_component in 0..n_comp {
                        let abaqus_component = if n_comp == 6 {
                            VTK_FROM_ABAQUS_TENSOR[vtk_component]
                        } else {
                            vtk_component
                        };
                        rows.push(means[e as usize * n_comp + abaqus_component]);
                    }
                }
                if nc > 0 && n_comp > 1 {
                    let rows = ndarray::ArrayView2::from_shape((nc, n_comp), &rows[..])
                        .map_err(hdf5::Error::from)
                        .at(p, "write", &object)?;
                    array
                        .write_slice(
                            rows,
                            slab(vec![
                                SliceOrIndex::from(k * nc..(k + 1) * nc),
                                SliceOrIndex::from(..),
                            ]),
                        )
                        .at(p, "write", &object)?;
                } else if nc > 0 {
                    array
                        .write_slice(
                            &rows[..],
                            slab(vec![SliceOrIndex::from(k * nc..(k + 1) * nc)]),
                        )
                        .at(p, "write", &object)?;
                }
            }
            append_scalar(offsets, k, (k * nc) as i64).at(p, "append", &object)?;
        }
        for offsets in &self.static_offsets {
            append_scalar(offsets, k, 0i64).at(p, "append", "/VTKHDF/Steps/*DataOffsets")?;
        }
        for (table, value) in &self.geometry_offsets {
            append_scalar(table, k, *value).at(p, "append", &table.name())?;
        }
        append_scalar(&self.values, k, frame.total_time).at(p, "append", "/VTKHDF/Steps/Values")?;
        self.steps
            .attr("NSteps")
            .and_then(|a| a.write_scalar(&((k + 1) as i64)))
            .at(p, "write", "/VTKHDF/Steps@NSteps")?;
        self.step_count += 1;
        self.last_time = Some(frame.total_time);
        Ok(())
    }
}

impl OpenStep {
    fn create(
        p: &Path,
        steps: &Group,
        meta: &StepMeta<'_>,
        index: u32,
    ) -> Result<OpenStep, OutputError> {
        let link = link_name(meta.name)?;
        let object = format!("/odb/steps/{link}");
        let group = steps.create_group(&link).at(p, "create", &object)?;
        group
            .new_attr::<u32>()
            .create("index")
            .and_then(|a| a.write_scalar(&index))
            .at(p, "write", &object)?;
        write_string_attr(&group, "name", meta.name).at(p, "write", &object)?;
        write_string_attr(&group, "procedure", meta.procedure).at(p, "write", &object)?;
        write_string_attr(&group, "description", meta.description).at(p, "write", &object)?;
        for (name, value) in [
            ("time_period", meta.time_period),
            ("start_total_time", meta.start_total_time),
        ] {
            group
                .new_attr::<f64>()
                .create(name)
                .and_then(|a| a.write_scalar(&value))
                .at(p, "write", &object)?;
        }
        group
            .new_attr::<u8>()
            .create("completed")
            .and_then(|a| a.write_scalar(&0u8))
            .at(p, "write", &object)?;
        let frames = group.create_group("frames").at(p, "create", &object)?;
        let column =
            |name: &str| {
                create_growing::<f64>(&frames, name, 0, &[], &[SERIES_CHUNK_ROWS], Some(f64::NAN))
                    .at(p, "create", &format!("{object}/frames/{name}"))
            };
        Ok(OpenStep {
            name: meta.name.to_string(),
            step_time: column("step_time")?,
            total_time: column("total_time")?,
            increment: create_growing::<u32>(
                &frames,
                "increment",
                0,
                &[],
                &[SERIES_CHUNK_ROWS],
                None,
            )
            .at(p, "create", &format!("{object}/frames/increment"))?,
            group,
            frames,
            frame_count: 0,
            nodal: HashMap::new(),
            element: HashMap::new(),
        })
    }

    fn object(&self, name: &str) -> String {
        format!("{}/{name}", self.frames.name())
    }

    fn write_nodal(
        &mut self,
        p: &Path,
        field: &NodalField<'_>,
        n_nodes: usize,
    ) -> Result<(), OutputError> {
        let f = self.frame_count;
        let object = self.object(field.variable.name());
        if !self.nodal.contains_key(&field.variable) {
            let rows = n_nodes.min(chunk_rows(3));
            let ds = create_growing::<f64>(
                &self.frames,
                field.variable.name(),
                f + 1,
                &[n_nodes, 3],
                &[1, rows, 3],
                Some(f64::NAN),
            )
            .at(p, "create", &object)?;
            self.nodal.insert(field.variable, ds);
        }
        let ds = &self.nodal[&field.variable];
        if n_nodes > 0 {
            ds.write_slice::<_, f64, _, _>(
                field.values,
                slab(vec![
                    SliceOrIndex::from(f),
                    SliceOrIndex::from(..),
                    SliceOrIndex::from(..),
                ]),
            )
            .at(p, "write", &object)?;
        }
        Ok(())
    }

    fn write_element(
        &mut self,
        p: &Path,
        field: &ElementField<'_>,
        means: &[f64],
        n_elem: usize,
    ) -> Result<(), OutputError> {
        let f = self.frame_count;
        let name = field.variable.name();
        let (n_ip, n_comp) = (field.integration_points, field.variable.component_count());
        if !self.element.contains_key(&field.variable) {
            let rows = n_elem.min(chunk_rows(n_ip * n_comp)).max(1);
            let at_points = create_growing::<f64>(
                &self.frames,
                name,
                f + 1,
                &[n_elem, n_ip, n_comp],
                &[1, rows, n_ip, n_comp],
                Some(f64::NAN),
            )
            .at(p, "create", &self.object(name))?;
            let mean_name = format!("{name}.mean");
            let mean_rows = n_elem.min(chunk_rows(n_comp)).max(1);
            let element_mean = create_growing::<f64>(
                &self.frames,
                &mean_name,
                f + 1,
                &[n_elem, n_comp],
                &[1, mean_rows, n_comp],
                Some(f64::NAN),
            )
            .at(p, "create", &self.object(&mean_name))?;
            for ds in [&at_points, &element_mean] {
                let components: Vec<VarLenUnicode> = field
                    .variable
                    .components()
                    .iter()
                    .map(|c| unicode(c))
                    .collect();
                ds.new_attr::<VarLenUnicode>()
                    .shape(components.len())
                    .create("components")
                    .and_then(|a| a.write_raw(&components))
                    .at(p, "write", &self.object(name))?;
            }
            self.element.insert(
                field.variable,
                ElementDatasets {
                    integration_points: n_ip,
                    at_points,
                    element_mean,
                },
            );
        }
        let datasets = &self.element[&field.variable];
        let object = self.object(name);
        // The frame's values are already in the dataset's (element, point, component) order:
        // one hyperslab for the whole frame, and one for the element means (a selection per
        // column cost more than the values, HDF5's selection iteration dominated the frame).
        if n_elem > 0 {
            let values = ndarray::ArrayView3::from_shape((n_elem, n_ip, n_comp), field.values)
                .map_err(hdf5::Error::from)
                .at(p, "write", &object)?;
            datasets
                .at_points
                .write_slice(
                    values,
                    slab(vec![
                        SliceOrIndex::from(f),
                        SliceOrIndex::from(..),
                        SliceOrIndex::from(..),
                        SliceOrIndex::from(..),
                    ]),
                )
                .at(p, "write", &object)?;
            let mean_object = self.object(&format!("{name}.mean"));
            let means = ndarray::ArrayView2::from_shape((n_elem, n_comp), means)
                .map_err(hdf5::Error::from)
                .at(p, "write", &mean_object)?;
            datasets
                .element_mean
                .write_slice(
                    means,
                    slab(vec![
                        SliceOrIndex::from(f),
                        SliceOrIndex::from(..),
                        SliceOrIndex::from(..),
                    ]),
                )
                .at(p, "write", &mean_object)?;
        }
        Ok(())
    }

    /// Grow every dataset of the step to `frame_count + 1` frames (missing fields: NaN).
    fn grow(&self, p: &Path) -> Result<(), OutputError> {
        let rows = self.frame_count + 1;
        for ds in self.nodal.values() {
            let mut shape = ds.shape();
            shape[0] = rows;
            ds.resize(shape).at(p, "resize", &ds.name())?;
        }
        for datasets in self.element.values() {
            for ds in [&datasets.at_points, &datasets.element_mean] {
                let mut shape = ds.shape();
                shape[0] = rows;
                ds.resize(shape).at(p, "resize", &ds.name())?;
            }
        }
        Ok(())
    }
}

impl OutputWriter for OdbWriter {
    fn begin_step(&mut self, meta: &StepMeta<'_>) -> Result<(), OutputError> {
        if let Some(open) = &self.open_step {
            return Err(OutputError::StepStillOpen {
                open: open.name.clone(),
                new: meta.name.to_string(),
            });
        }
        if self.step_names.iter().any(|n| n == meta.name) {
            return Err(OutputError::DuplicateStep {
                name: meta.name.to_string(),
                file: self.path.clone(),
            });
        }
        let steps = self
            .file
            .group("odb/steps")
            .at(&self.path, "open", "/odb/steps")?;
        let step = OpenStep::create(&self.path, &steps, meta, self.step_names.len() as u32)?;
        self.step_names.push(meta.name.to_string());
        self.open_step = Some(step);
        self.flush()
    }

    fn write_frame(&mut self, frame: &Frame<'_>) -> Result<(), OutputError> {
        let Some(mut step) = self.open_step.take() else {
            return Err(OutputError::NoOpenStep {
                call: "write_frame",
            });
        };
        let result = self.write_frame_in(&mut step, frame);
        self.open_step = Some(step);
        result?;
        self.flush()
    }

    fn write_history(&mut self, record: &HistoryRecord<'_>) -> Result<(), OutputError> {
        let p = self.path.clone();
        match *record {
            HistoryRecord::Value {
                variable,
                region,
                total_time,
                value,
            } => {
                let name = link_name(&format!("{variable}@{}", region.key()))?;
                let object = format!("/odb/history/{name}");
                if !self.history.contains_key(&name) {
                    let ds = create_growing::<f64>(
                        &self.history_group,
                        &name,
                        0,
                        &[2],
                        &[SERIES_CHUNK_ROWS, 2],
                        None,
                    )
                    .at(&p, "create", &object)?;
                    let (kind, region_name) = match region {
                        HistoryRegion::Set(set) => ("set", set.to_string()),
                        HistoryRegion::Node(label) => ("node", label.to_string()),
                        HistoryRegion::Element(label) => ("element", label.to_string()),
                    };
                    for (attr, text) in [
                        ("variable", variable),
                        ("region_kind", kind),
                        ("region", region_name.as_str()),
                    ] {
                        write_dataset_string_attr(&ds, attr, text).at(&p, "write", &object)?;
                    }
                    write_dataset_string_attr(&ds, "columns", "total_time, value")
                        .at(&p, "write", &object)?;
                    self.history.insert(name.clone(), ds);
                }
                let ds = &self.history[&name];
                let row = ds.shape()[0];
                ds.resize(vec![row + 1, 2]).at(&p, "resize", &object)?;
                ds.write_slice::<_, f64, _, _>(
                    &[[total_time, value]][..],
                    slab(vec![
                        SliceOrIndex::from(row..row + 1),
                        SliceOrIndex::from(..),
                    ]),
                )
                .at(&p, "append", &object)?;
            }
            HistoryRecord::Energies {
                total_time,
                energies,
            } => {
                if self.energy.is_none() {
                    self.energy = Some(EnergyDatasets::create(&p, &self.history_group)?);
                }
                if let Some(energy) = &self.energy {
                    energy.append(&p, total_time, energies)?;
                }
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), OutputError> {
        OdbWriter::flush(self)
    }

    fn end_step(&mut self, stats: &StepStatistics) -> Result<(), OutputError> {
        let Some(step) = self.open_step.take() else {
            return Err(OutputError::NoOpenStep { call: "end_step" });
        };
        let p = self.path.clone();
        let object = format!("/odb/steps/{}", link_name(&step.name)?);
        for (name, value) in [
            ("increments", stats.increments),
            ("cutbacks", stats.cutbacks),
            ("newton_iterations", stats.newton_iterations),
        ] {
            step.group
                .new_attr::<u32>()
                .create(name)
                .and_then(|a| a.write_scalar(&value))
                .at(&p, "write", &object)?;
        }
        step.group
            .new_attr::<f64>()
            .create("wall_time_seconds")
            .and_then(|a| a.write_scalar(&stats.wall_time_seconds))
            .at(&p, "write", &object)?;
        step.group
            .attr("completed")
            .and_then(|a| a.write_scalar(&1u8))
            .at(&p, "write", &object)?;
        self.stats.append(&p, &step.name, stats)?;
        self.flush()
    }

    fn finish(self: Box<Self>) -> Result<(), OutputError> {
        // A step still open (the run failed in it) stays marked `completed = 0`.
        self.flush()?;
        let path = self.path.clone();
        self.file.close().at(&path, "close", "file")
    }
}

impl OdbWriter {
    fn write_frame_in(
        &mut self,
        step: &mut OpenStep,
        frame: &Frame<'_>,
    ) -> Result<(), OutputError> {
        self.check_frame(step, frame)?;
        let p = self.path.clone();
        let f = step.frame_count;
        append_scalar(&step.step_time, f, frame.step_time).at(
            &p,
            "append",
            &step.object("step_time"),
        )?;
        append_scalar(&step.total_time, f, frame.total_time).at(
            &p,
            "append",
            &step.object("total_time"),
        )?;
        append_scalar(&step.increment, f, frame.increment).at(
            &p,
            "append",
            &step.object("increment"),
        )?;
        step.grow(&p)?;
        for field in frame.nodal {
            step.write_nodal(&p, field, self.node_count)?;
        }
        let mut means = Vec::with_capacity(frame.element.len());
        for field in frame.element {
            let m = element_means(
                field.values,
                field.integration_points,
                field.variable.component_count(),
            );
            step.write_element(&p, field, &m, self.element_count)?;
            means.push((field.variable, m));
        }
        step.frame_count += 1;
        self.vtk
            .append(&p, frame, &means, &self.vtk_cell_elements)?;
        Ok(())
    }
}

impl EnergyDatasets {
    fn create(p: &Path, history: &Group) -> Result<EnergyDatasets, OutputError> {
        let group = history
            .create_group("energy")
            .at(p, "create", "/odb/history/energy")?;
        let column = |name: &str| {
            create_growing::<f64>(&group, name, 0, &[], &[SERIES_CHUNK_ROWS], None).at(
                p,
                "create",
                &format!("/odb/history/energy/{name}"),
            )
        };
        Ok(EnergyDatasets {
            time: column("total_time")?,
            values: EnergyTotals::NAMES
                .iter()
                .map(|n| column(n))
                .collect::<Result<_, _>>()?,
        })
    }

    fn append(
        &self,
        p: &Path,
        total_time: f64,
        energies: &EnergyTotals,
    ) -> Result<(), OutputError> {
        let row = self.time.shape()[0];
        append_scalar(&self.time, row, total_time).at(
            p,
            "append",
            "/odb/history/energy/total_time",
        )?;
        for ((ds, value), name) in self
            .values
            .iter()
            .zip(energies.values())
            .zip(EnergyTotals::NAMES)
        {
            append_scalar(ds, row, value).at(
                p,
                "append",
                &format!("/odb/history/energy/{name}"),
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn element_means_skip_missing_points() {
        // Two elements, two points, one component; the second lacks its second point.
        let values = [1.0, 3.0, 5.0, f64::NAN];
        assert_eq!(element_means(&values, 2, 1), vec![2.0, 5.0]);
    }

    #[test]
    fn set_names_with_slashes_become_valid_links() {
        assert_eq!(
            link_name("Tire-1/BEAD").ok().as_deref(),
            Some("Tire-1%2FBEAD")
        );
        assert!(link_name(".").is_err());
    }

    #[test]
    fn dates_are_iso8601() {
        let date = utc_now_iso8601();
        assert_eq!(date.len(), 20, "{date}");
        assert!(date.ends_with('Z'));
    }
}
