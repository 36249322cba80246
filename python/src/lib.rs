//! Python bindings of gaitmap (`import gaitmap`): map files memory-mapped and checked like the
//! command line's, maps as numpy arrays without copies, generation with the GIL released and
//! Ctrl-C honoured, and plans in the command line's JSON shape. The Python package
//! (python/python/gaitmap) re-exports this module with its documentation and type stubs.

use gaitmap::backend;
use gaitmap::generate::{generate_with, Options, Request};
use gaitmap::index::{Binomials, MapId, MapKind};
use gaitmap::model::solid::{SolidParams, Vec3};
use gaitmap::model::{contacts_csv, AdhesionModel, Object, Params, Physics};
use gaitmap::plan::{self as planner, FileMaps, Kinematics, MapSource, Objective, OnDemandMaps, Plan, PlanRequest};
use gaitmap::store::{Columns, MapFile as Store, Output};
use gaitmap::Error;
use numpy::ndarray::ArrayView1;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyError, PyKeyboardInterrupt, PyMemoryError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// The command line's error as the Python exception a caller expects: OSError (and its
/// subclasses) for files, KeyboardInterrupt for an interruption, RuntimeError when the planner
/// finds no plan, ValueError for every bad parameter or input; the message is the CLI's.
fn err(e: Error) -> PyErr {
    let text = e.to_string();
    match e {
        // OSError(errno, message): Python picks the subclass (FileNotFoundError, ...) itself.
        Error::Io { source, .. } => match source.raw_os_error() {
            Some(code) => PyOSError::new_err((code, text)),
            None => PyOSError::new_err(text),
        },
        Error::Interrupted => PyKeyboardInterrupt::new_err(text),
        Error::Search { .. } => PyRuntimeError::new_err(text),
        _ => PyValueError::new_err(text),
    }
}

/// A contact set sampled or read, planar or solid (`gaitmap.sample`).
#[pyclass(frozen, module = "gaitmap")]
struct Contacts {
    object: Object,
    shape: Option<String>,
}

#[pymethods]
impl Contacts {
    /// Number of contacts N.
    fn __len__(&self) -> usize {
        self.object.len()
    }

    /// The columns of the CSV (`s,x,y,nx,ny,reachable,kappa` planar, `x,y,z,nx,ny,nz,reachable`
    /// solid) as numpy arrays.
    #[getter]
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        columns(py, &Columns::from(&self.object))
    }

    /// Whether the contacts lie on a solid (x, y, z) rather than a contour.
    #[getter]
    fn solid(&self) -> bool {
        matches!(self.object, Object::Space(_))
    }

    /// Write the contacts as the CSV `gaitmap sample` writes.
    fn to_csv(&self, path: PathBuf) -> PyResult<()> {
        let mut buf = Vec::new();
        match &self.object {
            Object::Plane(set) => contacts_csv::write(set, &mut buf),
            Object::Space(set) => contacts_csv::write_solid(set, &mut buf),
        }
        .map_err(|e| err(Error::io(&path, e)))?;
        Output::new(&path, &[], false).and_then(|o| o.write(&buf)).map_err(err)
    }

    fn __repr__(&self) -> String {
        let kind = if self.solid() { "solid" } else { "planar" };
        format!("<gaitmap.Contacts: {} {kind} contacts>", self.object.len())
    }
}

/// An open map file, memory-mapped with every checksum verified (`gaitmap.open`).
#[pyclass(frozen, module = "gaitmap")]
struct MapFile {
    file: Store,
    /// Where a map file generated without a path lived: removed once mapped.
    temporary: bool,
}

#[pymethods]
impl MapFile {
    /// Number of contacts N.
    #[getter]
    fn n(&self) -> usize {
        self.file.meta().n
    }

    /// Number of fingers K (maps M1..MK, D2..DK).
    #[getter]
    fn fingers(&self) -> usize {
        self.file.meta().fingers
    }

    /// The file's path (None for a map generated without one).
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        (!self.temporary).then(|| self.file.path().to_path_buf())
    }

    /// The physics parameters, as `gaitmap stats --json` prints them.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &serde_json::to_value(self.file.meta().params).expect("parameters serialise"))
    }

    /// The embedded contacts: the CSV's columns as numpy arrays.
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        columns(py, &self.file.meta().contacts)
    }

    /// Each map's member count, by name.
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for e in self.file.entries() {
            d.set_item(e.id.to_string(), self.file.map(e.id).map_err(err)?.count())?;
        }
        Ok(d)
    }

    /// The maps' names, in file order.
    #[getter]
    fn maps(&self) -> Vec<String> {
        self.file.entries().iter().map(|e| e.id.to_string()).collect()
    }

    /// Which shard a part file holds, or None for a whole file.
    #[getter]
    fn shard<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.file.part().map(|p| json_to_py(py, &serde_json::to_value(p).expect("serialises"))).transpose()
    }

    /// One map by name (`mf["M3"]`).
    fn __getitem__(slf: &Bound<'_, Self>, name: &str) -> PyResult<Map> {
        let id: MapId = name.parse().map_err(|e: Error| PyKeyError::new_err(e.to_string()))?;
        let me = slf.get();
        me.file.map(id).map_err(|e| PyKeyError::new_err(e.to_string()))?;
        Ok(Map { file: slf.clone().unbind(), id })
    }

    fn __contains__(&self, name: &str) -> bool {
        name.parse::<MapId>().is_ok_and(|id| self.file.map(id).is_ok())
    }

    fn __repr__(&self) -> String {
        let at = self.path().map_or("(in memory)".into(), |p| p.display().to_string());
        format!("<gaitmap.MapFile {at}: N = {}, K = {}, maps {}>", self.n(), self.fingers(), self.maps().join(" "))
    }
}

/// One map of a file: M_k (k-tuples, any order of indices) or D_k ((R..., removed)).
#[pyclass(frozen, module = "gaitmap")]
struct Map {
    file: Py<MapFile>,
    id: MapId,
}

impl Map {
    /// The file's rank table.
    fn binomials(&self) -> &Binomials {
        self.file.get().file.binomials()
    }

    fn view(&self) -> gaitmap::store::MapView<'_> {
        self.file.get().file.map(self.id).expect("checked when the Map was made")
    }

    /// The bit of `tuple` (M: any order; D: R in any order, then the removed finger), or a
    /// ValueError naming what is wrong.
    fn bit(&self, tuple: &[i64]) -> PyResult<u64> {
        let n = self.binomials().n();
        let k = self.id.k;
        if tuple.len() != k {
            return Err(PyValueError::new_err(format!("{} takes {k} indices, got {}", self.id, tuple.len())));
        }
        let mut t = Vec::with_capacity(k);
        for &i in tuple {
            if !(0..n as i64).contains(&i) {
                return Err(PyValueError::new_err(format!("index {i} is not a contact (the file has 0..{})", n - 1)));
            }
            t.push(i as u32);
        }
        let (rest, removed) = match self.id.kind {
            MapKind::Equilibrium => (&mut t[..], None),
            MapKind::Regrasp => {
                let (r, rho) = t.split_at_mut(k - 1);
                (r, Some(rho[0]))
            }
        };
        rest.sort_unstable();
        if rest.windows(2).any(|w| w[0] == w[1]) {
            return Err(PyValueError::new_err(format!("{tuple:?} repeats a contact")));
        }
        Ok(match removed {
            None => self.binomials().rank(rest),
            Some(rho) => self.binomials().regrasp_bit(rest, rho),
        })
    }

    /// Bit `bit`, or a ValueError where a part file does not hold it.
    fn get(&self, bit: u64) -> PyResult<bool> {
        self.view().bit(bit).ok_or_else(|| {
            PyValueError::new_err(format!("bit {bit} of {} is not in this file (a part holds only its shard)", self.id))
        })
    }
}

#[pymethods]
impl Map {
    /// The map's name, e.g. "M3".
    #[getter]
    fn name(&self) -> String {
        self.id.to_string()
    }

    /// Number of indices of a tuple (for D maps: R's fingers and the removed one).
    #[getter]
    fn k(&self) -> usize {
        self.id.k
    }

    /// Number of bits of the whole map: C(N, k) for M_k, C(N, k−1)·N for D_k.
    #[getter]
    fn bit_count(&self) -> u64 {
        self.view().entry.bit_count
    }

    /// First word of the map that this file holds: 0 in a whole file; in a part
    /// (`generate --shard`), where its range starts, so `words()[i]` is word `first_word + i`.
    #[getter]
    fn first_word(&self) -> u64 {
        self.view().entry.first_word
    }

    /// Number of members.
    fn __len__(&self) -> usize {
        self.view().count() as usize
    }

    /// Whether `tuple` is a member: M maps take k contact indices in any order, D maps take
    /// (R..., removed) with R in any order.
    fn contains(&self, tuple: Vec<i64>) -> PyResult<bool> {
        self.get(self.bit(&tuple)?)
    }

    fn __contains__(&self, tuple: Vec<i64>) -> PyResult<bool> {
        self.contains(tuple)
    }

    /// `contains` over each row of an (n, k) integer array: a bool array of n.
    fn contains_many<'py>(&self, py: Python<'py>, tuples: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        // Any integer array (members() gives uint32); floats and others are refused, not cut.
        let np = py.import("numpy")?;
        let array = np.call_method1("asarray", (tuples,))?;
        let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
        let ndim: usize = array.getattr("ndim")?.extract()?;
        if !(kind == "i" || kind == "u") || ndim != 2 {
            return Err(PyValueError::new_err(format!(
                "contains_many takes an (n, {}) integer array, got {ndim} dimensions of dtype kind '{kind}'",
                self.id.k
            )));
        }
        let tuples: PyReadonlyArray2<'py, i64> = array.call_method1("astype", ("int64",))?.extract()?;
        let a = tuples.as_array();
        if a.ncols() != self.id.k {
            return Err(PyValueError::new_err(format!(
                "{} takes rows of {} indices, the array has {} columns",
                self.id,
                self.id.k,
                a.ncols()
            )));
        }
        let mut out = Vec::with_capacity(a.nrows());
        let mut row = vec![0i64; self.id.k];
        for r in a.rows() {
            row.iter_mut().zip(r.iter()).for_each(|(d, s)| *d = *s);
            out.push(self.get(self.bit(&row)?)?);
        }
        Ok(PyArray1::from_vec(py, out))
    }

    /// Every member, in the order of `gaitmap list`: a (count, k) uint32 array (D maps: R
    /// ascending, then the removed finger).
    fn members<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let k = self.id.k;
        let count = self.view().count() as usize;
        let mut flat: Vec<u32> = Vec::new();
        flat.try_reserve_exact(count.saturating_mul(k)).map_err(|_| {
            PyMemoryError::new_err(format!("{} has {count} members, too many to hold as an array here", self.id))
        })?;
        // members() skips bits no valid map sets (a damaged file opened with verify=False).
        flat.extend(self.view().members().flatten());
        let rows = flat.len() / k;
        PyArray1::from_vec(py, flat).reshape([rows, k])
    }

    /// The map's little-endian uint32 words as a read-only numpy view of the mapped file: no
    /// copy, whatever the size; its base keeps the MapFile (and so the mapping) alive. Bit b of
    /// the map is bit b % 32 of word b // 32 (minus the first word a part file holds).
    fn words<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let owner = self.file.bind(py).clone().into_any();
        let view = ArrayView1::from(self.view().words);
        // SAFETY: the words live in the read-only mapping that `owner` holds, which never moves
        // or changes while it lives; numpy keeps `owner` as the array's base, and the array is
        // made read-only before Python sees it (writing to the mapping would fault). numpy lets
        // no view be made writeable again, as its base (a MapFile) offers no writable buffer:
        // MapFile must never get a buffer protocol or a close().

        let array = unsafe { PyArray1::borrow_from_array(&view, owner) };
        array.readwrite().make_nonwriteable();
        Ok(array)
    }

    /// M2 as an N×N bool array, symmetric, False on the diagonal.
    fn dense<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        if self.id != MapId::m(2) {
            return Err(PyValueError::new_err(format!("dense() is for M2; {} has slices (slice(...))", self.id)));
        }
        self.pairs(py, |i, j| (i != j).then(|| [i.min(j) as i64, i.max(j) as i64].to_vec()))
    }

    /// The pair picture of `gaitmap render`: M3 with one finger `fixed`, or D3 with the
    /// `removed` finger fixed, as an N×N bool array over the other two fingers.
    #[pyo3(signature = (fixed = None, removed = None))]
    fn slice<'py>(
        &self,
        py: Python<'py>,
        fixed: Option<i64>,
        removed: Option<i64>,
    ) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let n = self.binomials().n() as i64;
        let check = |name: &str, v: i64| {
            if (0..n).contains(&v) {
                Ok(v as usize)
            } else {
                Err(PyValueError::new_err(format!("{name} = {v} is not a contact (the file has 0..{})", n - 1)))
            }
        };
        match (self.id.kind, self.id.k, fixed, removed) {
            (MapKind::Equilibrium, 3, Some(f), None) => {
                let f = check("fixed", f)?;
                self.pairs(py, |i, j| (i != j && i != f && j != f).then(|| vec![i as i64, j as i64, f as i64]))
            }
            (MapKind::Regrasp, 3, None, Some(r)) => {
                let r = check("removed", r)?;
                self.pairs(py, |i, j| (i != j).then(|| vec![i as i64, j as i64, r as i64]))
            }
            _ => Err(PyValueError::new_err(format!(
                "{} has no such slice: M3 takes slice(fixed=i), D3 slice(removed=i); M2 has dense()",
                self.id
            ))),
        }
    }

    /// The colex bit of a tuple (as `contains` reads it).
    fn rank(&self, tuple: Vec<i64>) -> PyResult<u64> {
        self.bit(&tuple)
    }

    /// The tuple of a bit: M maps ascending, D maps (R ascending..., removed).
    fn unrank(&self, bit: u64) -> PyResult<Vec<u32>> {
        if bit >= self.bit_count() {
            return Err(PyValueError::new_err(format!("bit {bit} is past the map's {} bits", self.bit_count())));
        }
        let mut t = vec![0; self.id.k];
        self.binomials().tuple_of(self.id, bit, &mut t);
        Ok(t)
    }

    fn __repr__(&self) -> String {
        format!("<gaitmap.Map {}: {} members of {} bits>", self.id, self.__len__(), self.bit_count())
    }
}

impl Map {
    /// An N×N bool array: entry (i, j) is whether the tuple `of(i, j)` is a member (false
    /// where it is None).
    fn pairs<'py>(
        &self,
        py: Python<'py>,
        of: impl Fn(usize, usize) -> Option<Vec<i64>>,
    ) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let n = self.binomials().n();
        if n > MAX_PAIR_PICTURE {
            return Err(PyValueError::new_err(format!(
                "an N×N array of N = {n} would take {} GB; read members() or words() instead",
                (n as u64 * n as u64) >> 30
            )));
        }
        let mut out = vec![false; n * n];
        for i in 0..n {
            for j in 0..n {
                if let Some(t) = of(i, j) {
                    out[i * n + j] = self.get(self.bit(&t)?)?;
                }
            }
        }
        PyArray1::from_vec(py, out).reshape([n, n])
    }
}

/// Largest N of an N×N `dense()` or `slice()` array (2.5 GB of bools).
const MAX_PAIR_PICTURE: usize = 50_000;

/// A column dictionary of numpy arrays.
fn columns<'py>(py: Python<'py>, c: &Columns) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let f = |v: &Vec<f64>| PyArray1::from_slice(py, v);
    match c {
        Columns::Plane(c) => {
            for (name, v) in [("s", &c.s), ("x", &c.x), ("y", &c.y), ("nx", &c.nx), ("ny", &c.ny)] {
                d.set_item(name, f(v))?;
            }
            d.set_item("reachable", PyArray1::from_iter(py, c.reachable.iter().map(|&r| r != 0)))?;
            d.set_item("kappa", PyArray1::from_iter(py, c.kappa.iter().map(|k| k.unwrap_or(f64::NAN))))?;
        }
        Columns::Space(c) => {
            for (name, v) in [("x", &c.x), ("y", &c.y), ("z", &c.z), ("nx", &c.nx), ("ny", &c.ny), ("nz", &c.nz)] {
                d.set_item(name, f(v))?;
            }
            d.set_item("reachable", PyArray1::from_iter(py, c.reachable.iter().map(|&r| r != 0)))?;
        }
    }
    Ok(d)
}

/// A JSON value as Python objects (by Python's own json module, so floats and ints read as
/// the CLI's JSON reads in Python).
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// Open a map file: memory-mapped, header and every checksum verified (`verify=False` skips
/// the map checksums, as the CLI's `--no-verify`).
#[pyfunction]
#[pyo3(signature = (path, verify = true))]
fn open(py: Python<'_>, path: PathBuf, verify: bool) -> PyResult<MapFile> {
    // Checking gigabytes of checksums does not hold the GIL.
    let file = py.detach(|| Store::open(&path, verify)).map_err(err)?;
    Ok(MapFile { file, temporary: false })
}

/// Sample `samples` contacts of a shape, reachable by fingers of `radius`.
#[pyfunction]
fn sample(py: Python<'_>, shape: &str, samples: usize, radius: f64) -> PyResult<Contacts> {
    let object = py.detach(|| Object::sample(shape, samples, radius)).map_err(err)?;
    Ok(Contacts { object, shape: Some(shape.to_string()) })
}

/// The contacts `generate` was given: Contacts, a CSV path, or a shape with `samples`.
fn contacts_of(source: &Bound<'_, PyAny>, samples: Option<usize>, radius: f64) -> PyResult<(Object, Option<String>)> {
    if let Ok(c) = source.cast::<Contacts>() {
        if samples.is_some() {
            return Err(PyValueError::new_err("samples applies to a shape spec, not to Contacts"));
        }
        let c = c.get();
        return Ok((c.object.clone(), c.shape.clone()));
    }
    let text: String = match source.cast::<PyString>() {
        Ok(s) => s.extract::<String>()?,
        Err(_) => source.extract::<PathBuf>()?.to_string_lossy().into_owned(),
    };
    let py = source.py();
    match samples {
        Some(n) => Ok((py.detach(|| Object::sample(&text, n, radius)).map_err(err)?, Some(text))),
        None if text.contains(':') && !std::path::Path::new(&text).exists() => Err(PyValueError::new_err(format!(
            "'{text}' reads as a shape spec: give samples= to sample it (a contacts CSV path otherwise)"
        ))),
        None => Ok((py.detach(|| contacts_csv::read_any(std::path::Path::new(&text))).map_err(err)?, None)),
    }
}

/// The physics of `object`'s dimension from keyword arguments.
#[allow(clippy::too_many_arguments)]
fn physics(
    object: &Object,
    mu: f64,
    radius: f64,
    adhesion: f64,
    adhesion_model: &str,
    wext: Option<Vec<f64>>,
    cone_edges: Option<usize>,
    torsion: Option<f64>,
) -> PyResult<Physics> {
    let model: AdhesionModel = adhesion_model.parse().map_err(err)?;
    let wrench = |len: usize, form: &str| -> PyResult<Vec<f64>> {
        let w = wext.clone().unwrap_or_else(|| vec![0.0; len]);
        if w.len() != len {
            return Err(PyValueError::new_err(format!("wext takes {len} values {form}, got {}", w.len())));
        }
        Ok(w)
    };
    Ok(match object {
        Object::Plane(_) => {
            if cone_edges.is_some() || torsion.is_some() {
                return Err(PyValueError::new_err("cone_edges and torsion apply to solids only"));
            }
            let w = wrench(3, "(FX, FY, TZ)")?;
            let params = Params { mu, pull_off: adhesion, adhesion_model: model, wext: [w[0], w[1], w[2]], radius };
            params.validate().map_err(err)?;
            Physics::Plane(params)
        }
        Object::Space(_) => {
            let w = wrench(6, "(FX, FY, FZ, TX, TY, TZ)")?;
            Physics::Space(SolidParams {
                mu,
                pull_off: adhesion,
                adhesion_model: model,
                wext: std::array::from_fn(|i| w[i]),
                radius,
                edges: cone_edges.unwrap_or(8),
                torsion: torsion.unwrap_or(0.0),
            })
        }
    })
}

/// Compute every map of `fingers` fingers (see the Python docstring in gaitmap/__init__.py).
#[pyfunction]
#[pyo3(signature = (
    contacts_or_shape, fingers, mu, radius, adhesion = 0.0, adhesion_model = "exact", wext = None,
    backend = "auto", path = None, progress = None, samples = None, cone_edges = None, torsion = None,
    origin = None
))]
#[allow(clippy::too_many_arguments)]
fn generate(
    py: Python<'_>,
    contacts_or_shape: &Bound<'_, PyAny>,
    fingers: usize,
    mu: f64,
    radius: f64,
    adhesion: f64,
    adhesion_model: &str,
    wext: Option<Vec<f64>>,
    backend: &str,
    path: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
    samples: Option<usize>,
    cone_edges: Option<usize>,
    torsion: Option<f64>,
    origin: Option<(f64, f64, f64)>,
) -> PyResult<MapFile> {
    if let Some(n) = samples {
        gaitmap::generate::check_size(n, fingers).map_err(err)?;
    }
    let (object, shape) = contacts_of(contacts_or_shape, samples, radius)?;
    if origin.is_some() && matches!(object, Object::Plane(_)) {
        return Err(PyValueError::new_err("origin applies to solids only"));
    }
    if origin.is_some_and(|(x, y, z)| ![x, y, z].iter().all(|v| v.is_finite())) {
        return Err(PyValueError::new_err("origin: components must be finite numbers"));
    }
    let physics = physics(&object, mu, radius, adhesion, adhesion_model, wext, cone_edges, torsion)?;
    let origin = origin.map(|(x, y, z)| Vec3::new(x, y, z));
    let req = Request { object: &object, physics, fingers, shape, origin };
    req.validate().map_err(err)?;
    let backend = backend::select_for(backend, None, &object).map_err(err)?;
    // Without a path, a file in the temporary folder, removed once mapped (the mapping stays).
    let temporary = path.is_none();
    let scratch = match path {
        Some(_) => None,
        None => Some(tempfile::tempdir().map_err(|e| err(Error::io(std::env::temp_dir(), e)))?),
    };
    let target = path.clone().unwrap_or_else(|| scratch.as_ref().expect("made above").path().join("maps.gmap"));
    // The output must not be a file the input is read from: a CSV, or a shape's polygon or mesh.
    let inputs: Vec<PathBuf> = match contacts_or_shape.extract::<PathBuf>() {
        Ok(p) if samples.is_none() => vec![p],
        Ok(p) => Object::shape_file(&p.to_string_lossy()).map(PathBuf::from).into_iter().collect(),
        _ => Vec::new(),
    };
    let input_refs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
    let dest = Output::new(&target, &input_refs, false).map_err(err)?;
    let interrupt = AtomicBool::new(false);
    let pending: std::sync::Mutex<Option<PyErr>> = Default::default();
    // Between tiles: Python's signals (Ctrl-C) and the caller's progress callback, each with the
    // GIL taken back for the moment.
    let report = |done: u64, total: u64| {
        Python::attach(|py| {
            let failed =
                py.check_signals().err().or_else(|| progress.as_ref().and_then(|cb| cb.call1(py, (done, total)).err()));
            if let Some(e) = failed {
                pending.lock().expect("not poisoned").get_or_insert(e);
                interrupt.store(true, Ordering::SeqCst);
            }
        })
    };
    let result = py.detach(|| generate_with(&req, backend.as_ref(), &dest, &Options::default(), &report, &interrupt));
    if let Some(e) = pending.lock().expect("not poisoned").take() {
        return Err(e);
    }
    result.map_err(err)?;
    let file = py.detach(|| Store::open(&target, true)).map_err(err)?;
    drop(scratch);
    Ok(MapFile { file, temporary })
}

/// Plan a rotation over a map file (see the Python docstring in gaitmap/__init__.py).
#[pyfunction]
#[pyo3(signature = (
    map_file, rotate_deg, start = None, weight = 1.0, on_demand = false, fingers = None,
    objective = "distance", seeds = 64, max_expansions = 3_000_000, max_memory = 4 << 30
))]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
    py: Python<'py>,
    map_file: &Bound<'py, MapFile>,
    rotate_deg: f64,
    start: Option<Vec<u32>>,
    weight: f64,
    on_demand: bool,
    fingers: Option<usize>,
    objective: &str,
    seeds: usize,
    max_expansions: usize,
    max_memory: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let file = &map_file.get().file;
    let meta = file.meta();
    let kin = Kinematics::of_map(meta).map_err(err)?;
    let fingers = fingers.unwrap_or(meta.fingers);
    let objective = match objective {
        "distance" => Objective::Distance,
        "regrasps" => Objective::Regrasps,
        other => return Err(PyValueError::new_err(format!("objective '{other}' is not 'distance' or 'regrasps'"))),
    };
    let interrupt = AtomicBool::new(false);
    // Made and searched without the GIL; Ctrl-C is looked for every few thousand expansions.
    let search = |maps: &dyn MapSource| {
        let signals = |_: &planner::SearchProgress| {
            if Python::attach(|py| py.check_signals()).is_err() {
                interrupt.store(true, Ordering::SeqCst);
            }
        };
        let req = PlanRequest {
            rotate_deg,
            fingers,
            start: start.clone(),
            seeds,
            heuristic: true,
            max_expansions,
            max_memory,
            weight,
            objective,
            interrupt: Some(&interrupt),
            progress: Some(&signals),
        };
        planner::plan(&kin, maps, &req)
    };
    let found: gaitmap::Result<Plan> = if on_demand {
        let planar = meta.planar("the planner").map_err(err)?;
        let problem = gaitmap::model::Problem::new(&planar.contacts.to_set(), planar.params);
        py.detach(|| search(&OnDemandMaps::new(&problem, fingers, Some(&interrupt))?))
    } else {
        let maps = FileMaps::new(file).map_err(err)?;
        py.detach(|| search(&maps))
    };
    let found = found.map_err(err)?;
    json_to_py(py, &serde_json::to_value(&found).expect("plans serialise"))
}

/// Replay a plan (a dict as `plan` returns, or its JSON text) against a map file; returns the
/// problems found, an empty list for a valid plan.
#[pyfunction]
fn validate_plan(py: Python<'_>, plan: &Bound<'_, PyAny>, map_file: &Bound<'_, MapFile>) -> PyResult<Vec<String>> {
    let text: String = match plan.cast::<PyString>() {
        Ok(s) => s.extract::<String>()?,
        Err(_) => py.import("json")?.call_method1("dumps", (plan,))?.extract()?,
    };
    let plan: Plan =
        serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("not a gaitmap plan: {e}")))?;
    let file = &map_file.get().file;
    let kin = Kinematics::of_map(file.meta()).map_err(err)?;
    let maps = FileMaps::new(file).map_err(err)?;
    Ok(planner::validate(&plan, &kin, &maps as &dyn MapSource))
}

/// The native module; `import gaitmap` re-exports it.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Contacts>()?;
    m.add_class::<MapFile>()?;
    m.add_class::<Map>()?;
    m.add_function(wrap_pyfunction!(open, m)?)?;
    m.add_function(wrap_pyfunction!(sample, m)?)?;
    m.add_function(wrap_pyfunction!(generate, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(validate_plan, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
